#pragma once
// Paths to the shared measured data (../shared/data beside the repository; never copied into it).
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "brdf/units.h"

namespace test {

inline std::filesystem::path shared_data() { return GANTRY_SHARED_DATA_DIR; }
inline std::filesystem::path nbrdf_dir() { return shared_data() / "nbrdf" / "merl"; }

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("test data missing: " + p.string());
  return nlohmann::json::parse(in);
}

// A fresh folder under the build tree for files a test writes.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("gantry-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}


}  // namespace test
