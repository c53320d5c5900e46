#pragma once
// The number of lines of a text file (0 when it cannot be read): journals are counted this way.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

namespace test {

inline std::size_t line_count(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

}  // namespace test
