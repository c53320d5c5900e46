#pragma once
// What a scan job is asked to do, the same from the command line (dry run), the HTTP API and a
// resumed scan's request.json. Field names are the JSON names; errors name the field, the value and
// the bound, in those words (never a command-line flag).
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "brdf/error.h"
#include "brdf/reconstruction.h"

namespace gantry::daemon {

// An InputError about one field of a request (HTTP 400 naming `field`).
class RequestError : public brdf::InputError {
 public:
  RequestError(std::string field, const std::string& message)
      : brdf::InputError(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

inline constexpr int kMaxScanSamples = 200;

struct ScanRequest {
  std::string name;                      // the sample's name (history); 1..128 printable characters
  std::string operator_name;             // JSON "operator"; may be empty
  int samples = 20;                      // [1, kMaxScanSamples]
  std::string material;                  // simulated gantry: the ground truth (truth_material.h); empty: the default
  std::string directions = "optimized";  // optimized | table1 | industry | random (| DIRS.json from the command line)
  std::uint64_t seed = 1;                // direction optimiser seed
  int restarts = 50;                     // [1, 100000]
  std::optional<std::uint64_t> sim_seed; // overrides /simulation/seed for this scan
  brdf::Pipeline reconstruction = brdf::Pipeline::best;
  bool render = true;
  int render_size_px = 256;              // [16, 2048]
  bool raw_frames = false;               // keep every merged frame (frames/*.pgm)
};

// Every field checked; RequestError naming the first bad one.
void validate(const ScanRequest& r);
nlohmann::json to_json(const ScanRequest& r);
// From a JSON object: unknown fields, wrong types, non-integers and out-of-range values refused.
ScanRequest scan_request_from_json(const nlohmann::json& j);

}  // namespace gantry::daemon
