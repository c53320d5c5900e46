#pragma once
// What a scan job is asked to do, the same from the command line (dry run), the HTTP API and a
// resumed scan's request.json. Field names are the JSON names; errors name the field, the value and
// the bound, in those words (never a command-line flag).
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/request_fields.h"
#include "brdf/reconstruction.h"
#include "qc/verdict.h"

namespace gantry::daemon {

// An InputError about one field of a request (HTTP 400 naming `field`): the base reader's error.
using RequestError = brdf::FieldError;

inline constexpr int kMaxScanSamples = 200;

// A QC job: the part against a golden reference (docs/qc.md). JSON "qc": {"reference", "tolerances",
// "early_stop", "min_samples", "confirm", "seed", "members", "model_residual"}; tolerances as tolerances_from_json().
struct QcRequest {
  std::string reference;  // a scan id (its samples), or a material spec as `material` (known exactly)
  brdf::qc::Tolerances tolerances = brdf::qc::default_tolerances();
  bool early_stop = true;  // stop measuring as soon as the verdict cannot change
  int min_samples = 3;     // [1, samples]: no verdict from fewer
  int confirm = 2;         // [1, 10]: looks in a row with the same decided verdict before an early stop
  std::uint64_t seed = 1;  // the uncertainty ensemble's draws
  int members = 100;       // [20, 2000] draws per ensemble
  std::optional<double> model_residual;  // [0, 2] mapped units; default: the model's (docs/qc.md)
};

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
  std::optional<QcRequest> qc;           // a QC job
};

// Every field checked; RequestError naming the first bad one.
void validate(const ScanRequest& r);
nlohmann::json to_json(const ScanRequest& r);
// From a JSON object: unknown fields, wrong types, non-integers and out-of-range values refused.
ScanRequest scan_request_from_json(const nlohmann::json& j);

// Tolerances: {"delta_e00": T or {"-15": T, "15": T, ...}, "gloss_gu": T or {"20": T, "60": T, "85": T},
// "coverage": P}; T a number (CIEDE2000 in [0.01, 100], gloss units in [0.1, 2000]) or null (reported,
// not checked); an angle left out keeps its default; P in [0.5, 0.999]. `field` prefixes error fields.
brdf::qc::Tolerances tolerances_from_json(const nlohmann::json& j, const std::string& field = "tolerances");
nlohmann::json to_json(const brdf::qc::Tolerances& t);

}  // namespace gantry::daemon
