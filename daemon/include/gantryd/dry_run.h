#pragma once
// `gantryd dry-run`: a whole scan in one process on the simulated gantry. Plans the directions (the
// optimiser restricted to the cells this gantry reaches, or a named set), scans the simulated sample,
// reconstructs, and writes into the output folder:
//   run.json             the run's id and the files it writes (a later run into the folder removes them
//                        first, so the folder never mixes two runs; report.json carries the id too)
//   samples.json         the measured samples (SAMPLES.json), rewritten after every sample (journal)
//   plan.json            PLAN.json of the scan
//   reconstruction.binary  the full BRDF (MERL format)
//   report.json          directions, poses, measured values with uncertainty, times, error against
//                        the ground truth (truth.mapped_rmse, truth.mapped_rmse_noise_free), config
//                        hash, model checksum and seeds
//   truth.png, reconstruction.png, comparison.png   sphere renderings
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "brdf/reconstruction.h"
#include "gantry/geometry.h"
#include "gantry/hw/axis.h"

namespace gantry::daemon {

struct DryRunOptions {
  std::filesystem::path config;
  std::filesystem::path model;
  int samples = 20;
  std::string material;                 // empty: the default analytic material
  std::filesystem::path out;
  std::string directions = "optimized"; // optimized | table1 | industry | random | DIRS.json
  std::uint64_t seed = 1;               // direction optimiser seed
  int restarts = 50;
  std::optional<std::uint64_t> sim_seed;  // overrides /simulation/seed
  brdf::ReconstructionOptions reconstruction;
  bool render = true;
  int render_size_px = 256;
  // Test hooks: the simulated world's own geometry (a miswired gantry) and a wrapper of the axes
  // the controller sees (a unit bug).
  std::function<std::unique_ptr<Geometry>()> sim_physics;
  std::function<std::unique_ptr<hw::Axis>(std::unique_ptr<hw::Axis>)> wrap_axis;
};

struct DryRunResult {
  nlohmann::json report;
  bool complete = false;
  double mapped_rmse = 0, mapped_rmse_noise_free = 0;
};

DryRunResult dry_run(const DryRunOptions& o);

// The default model: $GANTRY_MODEL, else the one the build trains (build/default.model).
std::filesystem::path default_model_path();

}  // namespace gantry::daemon
