#pragma once
// DIRS.json and SAMPLES.json (../shared/docs/interfaces.md). Angles in files are degrees.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/directions.h"
#include "brdf/reconstruction.h"

namespace brdf {

struct DirsFile {
  std::string mode = "point";
  std::vector<HalfDiff> directions;  // point mode
  std::vector<int> slices;           // sphere mode: theta_d bins
  double condition_number = 0;      // +inf for a singular set (null in the file)
  int components_used = 0;
  std::string model_checksum;
};

// Throws InputError naming the file and the JSON pointer of a bad field.
DirsFile read_dirs(const std::filesystem::path& path);
DirsFile parse_dirs(const std::string& text, const std::filesystem::path& where);

// One point-mode direction as written: angles of the cell's bin start and the cell.
nlohmann::json direction_json(const merl::Cell& cell);
nlohmann::json dirs_json(const Model& model, const DirectionSet& set, const nlohmann::json& extra);

std::vector<Sample> read_samples(const std::filesystem::path& path);
// The largest |rgb| or sigma a samples file (and a scan journal) may hold [1/sr]: no measured BRDF comes
// near it (the brightest MERL peaks are about 1e4).
inline constexpr double kMaxBrdf = 1e7;
std::vector<Sample> parse_samples(const std::string& text, const std::filesystem::path& where);

// Writes through the output layer (base/output_file.h): a reader or a crash never sees half a file,
// and no input is replaced.
void write_json(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace brdf

namespace brdf {
// MASK.bin: 1,458,000 bytes, one per MERL cell, 1 = measurable. Throws InputError for another size or
// a byte other than 0 and 1.
std::vector<std::uint8_t> read_mask(const std::filesystem::path& path);
std::vector<std::uint8_t> parse_mask(const std::string& bytes, const std::filesystem::path& where);
}  // namespace brdf
