#pragma once
// Scratch space of one test process under the temp directory, named PREFIX-NAME-PID so that parallel
// ctest runs never share it.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace test {

inline std::filesystem::path scratch_path(const std::string& prefix, const std::string& name) {
  return std::filesystem::temp_directory_path() / (prefix + "-" + name + "-" + std::to_string(::getpid()));
}

// A fresh, empty folder (emptied if a previous call left files).
inline std::filesystem::path scratch_folder(const std::string& prefix, const std::string& name) {
  const std::filesystem::path p = scratch_path(prefix, name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace test
