#pragma once
// Paths to the shared measured data (../shared/data beside the repository; never copied into it).
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace test {

inline std::filesystem::path shared_data() { return GANTRY_SHARED_DATA_DIR; }
inline std::filesystem::path nbrdf_dir() { return shared_data() / "nbrdf" / "merl"; }

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("test data missing: " + p.string());
  return nlohmann::json::parse(in);
}

}  // namespace test
