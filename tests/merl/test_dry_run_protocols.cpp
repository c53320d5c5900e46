// The whole dry run with every device behind a real protocol (config/sim-protocols.json: Modbus TCP and
// RTU drives, a GRBL controller, a serial light controller, a GigE Vision camera, all peers on
// 127.0.0.1 or pty pairs) against the in-process simulation (config/sim.json): the same plan, and the
// same result within the noise.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "gantryd/dry_run.h"

namespace fs = std::filesystem;

namespace {

gantry::daemon::DryRunOptions options(const std::string& config, const std::string& name) {
  gantry::daemon::DryRunOptions o;
  o.config = fs::path(GANTRY_SOURCE_DIR) / "config" / config;
  o.model = fs::path(GANTRY_FIXTURE_DIR) / "merl90.model";
  o.request.material = (fs::path(GANTRY_SHARED_DATA_DIR) / "nbrdf" / "merl" / "specular-violet-phenolic.json").string();
  o.request.samples = 20;
  o.request.restarts = 10;
  o.request.seed = 3;
  o.request.sim_seed = 11;
  o.request.render = false;
  o.out = fs::temp_directory_path() / ("gantry-dry-" + name + "-" + std::to_string(::getpid()));
  return o;
}

nlohmann::json read(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

// GANTRY_TEST_TIME_SCALE (the sanitizer build sets 10): how much slower than a plain build this one
// runs. The camera peer's frames come that much later, past the real-time floor a grab waits
// (transport_latency_s, 0.5 s), so the run uses a copy of the config with the floor scaled, beside
// copies of the files it names.
double time_scale() {
  const char* v = std::getenv("GANTRY_TEST_TIME_SCALE");
  return v ? std::max(1.0, std::atof(v)) : 1.0;
}

fs::path scaled_config(const fs::path& dir, double scale) {
  const fs::path source = fs::path(GANTRY_SOURCE_DIR) / "config";
  fs::create_directories(dir);
  for (const char* sub : {"drives", "lights"})
    fs::copy(source / sub, dir / sub, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  nlohmann::json c = read(source / "sim-protocols.json");
  auto& latency = c["camera"]["backend"]["transport_latency_s"];
  latency = std::min(30.0, scale * latency.get<double>());
  std::ofstream(dir / "sim-protocols.json") << c.dump(1);
  return dir / "sim-protocols.json";
}

}  // namespace

TEST_CASE("dry run over real protocols: the plan of sim.json, the result within the noise", "[dry-run][loopback]") {
  const auto so = options("sim.json", "sim");
  auto po = options("sim-protocols.json", "protocols");
  const fs::path config_dir = fs::temp_directory_path() / ("gantry-dry-config-" + std::to_string(::getpid()));
  if (time_scale() > 1) po.config = scaled_config(config_dir, time_scale());
  const auto sim = gantry::daemon::dry_run(so);
  const auto proto = gantry::daemon::dry_run(po);
  INFO(proto.report.dump(1).substr(0, 3000));
  REQUIRE(sim.complete);
  REQUIRE(proto.complete);
  // The same poses in the same order (the plan depends on the description, not on the backends).
  const auto sp = read(so.out / "plan.json"), pp = read(po.out / "plan.json");
  CHECK(sp["poses"] == pp["poses"]);
  CHECK(sp["planned_time_s"] == pp["planned_time_s"]);
  CHECK(proto.report["samples"].size() == 20);
  INFO("sim " << sim.mapped_rmse << " (noise-free " << sim.mapped_rmse_noise_free << "), protocols " << proto.mapped_rmse
              << " (noise-free " << proto.mapped_rmse_noise_free << ")");
  CHECK(proto.mapped_rmse <= 1.25 * sim.mapped_rmse_noise_free + 0.01);
  CHECK(proto.mapped_rmse <= 1.25 * proto.mapped_rmse_noise_free + 0.01);
  CHECK(proto.report["skipped"]["calibrations"] == 1);
  fs::remove_all(so.out);
  fs::remove_all(po.out);
  fs::remove_all(config_dir);
}
