#pragma once
// `gantryd dry-run`: a whole scan in one process on the simulated gantry, through the scan job of the
// service (scan_job.h, which lists the files of a scan's folder). The output folder also holds
//   run.json   the run's id and the files it wrote; report.json carries the id as "scan"
// and is replaced as a set: the run writes into OUT/.run-XXXXXX and moves its files in only once all
// are written (the earlier run's other files are removed then), so a failed write or a kill leaves the
// earlier run whole. A folder with files no dry run wrote, one holding an input of the run, or one
// another dry run is writing (OUT/.dry-run.lock) is refused (InputError).
// report.json has the error against the ground truth (truth.mapped_rmse, truth.mapped_rmse_noise_free).
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "gantry/geometry.h"
#include "gantry/hw/axis.h"
#include "gantryd/formats/scan_request.h"

namespace gantry::daemon {

struct DryRunOptions {
  std::filesystem::path config;
  std::filesystem::path model;
  std::filesystem::path out;
  ScanRequest request;  // name defaults to "dry run"; material empty: the default analytic material
  // The plan cache's folder (plan_cache.h), never inside `out`; none: every run plans.
  std::optional<std::filesystem::path> plan_cache;
  // Test hooks: the simulated world's own geometry (a miswired gantry) and a wrapper of the axes
  // the controller sees (a unit bug).
  std::function<std::unique_ptr<Geometry>()> sim_physics;
  std::function<std::unique_ptr<hw::Axis>(std::unique_ptr<hw::Axis>)> wrap_axis;
  DryRunOptions() { request.name = "dry run"; }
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
