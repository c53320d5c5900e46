// End-to-end dry runs on the simulated gantry with a MERL material from ../shared/data (NBRDF) and the
// 90-material model of the `merl90` fixture: plan, move, measure, reconstruct, compare with the truth.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/units.h"
#include "brdf/dirs_file.h"
#include "brdf/merl_binary.h"
#include "gantry/geometry.h"
#include "gantryd/engine/dry_run.h"
#include "sim_config.h"
#include "scratch.h"

namespace {

namespace fs = std::filesystem;

// The output folder of a named run (the same for every call in this process).
fs::path scratch(const std::string& name) {
  return test::scratch_path("gantry-dry", name);
}

gantry::daemon::DryRunOptions options(const std::string& name) {
  gantry::daemon::DryRunOptions o;
  o.config = test::sim_config_path();
  o.model = fs::path(GANTRY_FIXTURE_DIR) / "merl90.model";
  o.request.material = (fs::path(GANTRY_SHARED_DATA_DIR) / "nbrdf" / "merl" / "specular-violet-phenolic.json").string();
  o.request.samples = 20;
  o.request.restarts = 10;
  o.request.seed = 3;
  o.request.sim_seed = 11;
  o.request.render = false;
  o.out = scratch(name);
  return o;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A drive that reads the controller's degrees as radians: the wrong unit at the driver boundary.
class DegreesAsRadians final : public gantry::hw::Axis {
 public:
  explicit DegreesAsRadians(std::unique_ptr<gantry::hw::Axis> a) : a_(std::move(a)) {}
  const gantry::hw::AxisSpec& spec() const override { return a_->spec(); }
  gantry::hw::Status connect() override { return a_->connect(); }
  gantry::hw::Result<gantry::hw::DeviceInfo> info() override { return a_->info(); }
  gantry::hw::Status start_homing() override { return a_->start_homing(); }
  gantry::hw::Status start_move(double p) override { return a_->start_move(brdf::deg_to_rad(p)); }
  gantry::hw::Status wait_idle(double t) override { return a_->wait_idle(t); }
  gantry::hw::Result<gantry::hw::AxisState> state() override {
    auto s = a_->state();
    if (!s) return s;
    auto v = s.value();
    v.position = brdf::rad_to_deg(v.position);
    v.target = brdf::rad_to_deg(v.target);
    return v;
  }
  gantry::hw::Status stop() override { return a_->stop(); }
  gantry::hw::Status reset_alarm() override { return a_->reset_alarm(); }

 private:
  std::unique_ptr<gantry::hw::Axis> a_;
};

// A geometry whose light and camera are wired the other way round.
class Swapped final : public gantry::Geometry {
 public:
  Swapped() : g_(gantry::make_geometry("two_arm_spherical")) {}
  std::string_view name() const override { return "swapped"; }
  std::span<const gantry::JointRole> roles() const override { return g_->roles(); }
  gantry::ArmDirections forward(const gantry::Joints& q) const override {
    const auto a = g_->forward(q);
    return {a.camera, a.light};
  }
  std::vector<gantry::Joints> inverse(const gantry::ArmDirections& a) const override {
    return g_->inverse({a.camera, a.light});
  }

 private:
  std::unique_ptr<gantry::Geometry> g_;
};

const gantry::daemon::DryRunResult& reference_run() {
  static const auto r = gantry::daemon::dry_run(options("reference"));
  return r;
}

}  // namespace

TEST_CASE("dry run: 20 samples of a MERL material are as good as noise-free samples at the same cells", "[dry-run]") {
  const auto& r = reference_run();
  REQUIRE(r.complete);
  INFO("scan " << r.mapped_rmse << ", noise-free " << r.mapped_rmse_noise_free);
  CHECK(r.mapped_rmse <= 1.25 * r.mapped_rmse_noise_free + 0.01);
  CHECK(r.mapped_rmse > 0);
  const auto& rep = r.report;
  CHECK(rep["status"] == "complete");
  CHECK(rep["samples"].size() == 20);
  CHECK(rep["truth"]["mapped_rmse"].get<double>() == r.mapped_rmse);
  // The rendering's floor, the truth's projection onto all components, is closer than 20 samples get.
  const auto& img = rep["truth"]["image"];
  INFO("image " << img.dump());
  CHECK(img["floor"]["mean_levels"].get<double>() < img["mean_levels"].get<double>());
  CHECK(img["floor"]["max_levels"].get<int>() >= 0);
  CHECK(rep["config"]["hash"].get<std::string>().size() == 16);
  CHECK(rep["model"]["checksum"].get<std::string>().size() == 16);
  CHECK(rep["seeds"]["simulation"] == 11);
  CHECK(rep["seeds"]["directions"] == 3);
  CHECK(rep["plan"]["unreachable"] == 0);
  for (const auto& s : rep["samples"]) {
    for (int c = 0; c < 3; ++c) CHECK(s["sigma"][c].get<double>() > 0);
    CHECK(s["move_time_s"].get<double>() >= 0);
    CHECK(!s["exposures_us"].empty());
  }
  CHECK(rep["times"]["move_s"].get<double>() > 0);
  CHECK(rep["times"]["exposure_s"].get<double>() > 0);
  const fs::path out = options("reference").out;
  CHECK(brdf::read_merl_binary(out / "reconstruction.binary").raw.size() == 3 * 1458000);
  // The journal is a SAMPLES.json `brdf reconstruct` reads.
  CHECK(brdf::read_samples(out / "samples.json").size() == 20);
  const auto plan = nlohmann::json::parse(slurp(out / "plan.json"));
  CHECK(plan["planned_time_s"].get<double>() < plan["table_order_time_s"].get<double>());
}

TEST_CASE("dry run: the same seeds give the same files", "[dry-run]") {
  const auto& a = reference_run();
  REQUIRE(a.complete);
  auto o = options("repeat");
  const auto b = gantry::daemon::dry_run(o);
  REQUIRE(b.complete);
  CHECK(slurp(o.out / "samples.json") == slurp(options("reference").out / "samples.json"));
  CHECK(slurp(o.out / "plan.json") == slurp(options("reference").out / "plan.json"));
  CHECK(b.mapped_rmse == a.mapped_rmse);
}

TEST_CASE("dry run: a QC reference material is opened by its own spec, not as the part", "[dry-run]") {
  auto o = options("qc-material");
  o.request.material = "sample:orange-lacquer,tint=0.8/0.8/1";
  o.request.samples = 4;
  o.request.qc = gantry::daemon::QcRequest{};
  o.request.qc->reference = "sample:orange-lacquer";
  o.request.qc->early_stop = false;
  o.request.qc->members = 20;
  const auto r = gantry::daemon::dry_run(o);
  REQUIRE(r.complete);
  const auto& t = r.report["qc"]["truth"];
  CHECK(r.report["qc"]["reference"]["name"] == "sample-orange-lacquer");
  CHECK(t["figures"] != t["reference_figures"]);
  CHECK(t["verdict"] == "fail");
  fs::remove_all(o.out);
}

TEST_CASE("dry run: degrees read as radians by the drives make the error several times larger", "[dry-run]") {
  const auto& good = reference_run();
  auto o = options("units");
  // Exact rotary axes, so that the unit is the only thing wrong: through the x 57.3 of the bug, a
  // 0.01 deg positioning error would read back as 0.6 deg and the motion controller would refuse
  // moves whose path it then sees too close to the separation limit.
  auto j = nlohmann::json::parse(slurp(o.config));
  for (auto& a : j["axes"])
    if (a["type"] == "rotary") a["backend"]["positioning_error_sd"] = 0, a["backend"]["encoder_resolution"] = 0;
  // Beside the output folder, not in it: an output folder never holds an input.
  o.config = o.out.string() + "-sim-exact.json";
  std::ofstream(o.config) << j.dump(2);
  o.wrap_axis = [](std::unique_ptr<gantry::hw::Axis> a) -> std::unique_ptr<gantry::hw::Axis> {
    if (a->spec().kind != gantry::hw::AxisKind::rotary) return a;
    return std::make_unique<DegreesAsRadians>(std::move(a));
  };
  const auto bad = gantry::daemon::dry_run(o);
  REQUIRE(bad.complete);
  INFO("correct " << good.mapped_rmse << ", wrong unit " << bad.mapped_rmse);
  CHECK(bad.mapped_rmse > 3 * good.mapped_rmse);
}

TEST_CASE("dry run: light and camera swapped in the geometry make the error several times larger", "[dry-run]") {
  const auto& good = reference_run();
  auto o = options("swapped");
  o.sim_physics = [] { return std::make_unique<Swapped>(); };
  const auto bad = gantry::daemon::dry_run(o);
  REQUIRE(bad.complete);
  INFO("correct " << good.mapped_rmse << ", swapped " << bad.mapped_rmse);
  CHECK(bad.mapped_rmse > 3 * good.mapped_rmse);
}

TEST_CASE("dry run: a lamp failure mid-scan keeps the samples measured so far", "[dry-run]") {
  // A copy of the default config with a lamp failure at the 20th light check.
  auto j = nlohmann::json::parse(slurp(test::sim_config_path()));
  j["simulation"]["faults"] = {{{"device", "light"}, {"kind", "failure"}, {"at", 20}}};
  auto o = options("lamp");
  const fs::path cfg = o.out.string() + "-sim-lamp.json";
  std::ofstream(cfg) << j.dump(2);
  o.config = cfg;
  const auto r = gantry::daemon::dry_run(o);
  CHECK(!r.complete);
  CHECK(r.report["status"] == "failed");
  CHECK(r.report["error"].get<std::string>().find("lamp failure") != std::string::npos);
  const auto kept = brdf::read_samples(o.out / "samples.json");
  CHECK(kept.size() == r.report["samples"].size());
  CHECK(!kept.empty());
  CHECK(kept.size() < 20);
}
