// The whole dry run with every device behind a real protocol (config/sim-protocols.json: Modbus TCP and
// RTU drives, a GRBL controller, a serial light controller, a GigE Vision camera, all peers on
// 127.0.0.1 or pty pairs) against the in-process simulation (config/sim.json): the same plan, and the
// same result within the noise.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include <nlohmann/json.hpp>

#include "gantryd/engine/dry_run.h"
#include "subprocess.h"
#include "scratch.h"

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
  o.out = test::scratch_path("gantry-dry", name);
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

// A copy of sim-protocols.json beside copies of the files it names, with the camera's real-time floor
// scaled and `edit` applied.
fs::path edited_config(const fs::path& dir, double scale, const std::function<void(nlohmann::json&)>& edit = {}) {
  const fs::path source = fs::path(GANTRY_SOURCE_DIR) / "config";
  fs::create_directories(dir);
  for (const char* sub : {"drives", "lights"})
    fs::copy(source / sub, dir / sub, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  nlohmann::json c = read(source / "sim-protocols.json");
  auto& latency = c["camera"]["backend"]["transport_latency_s"];
  latency = std::min(30.0, scale * latency.get<double>());
  if (edit) edit(c);
  std::ofstream(dir / "sim-protocols.json") << c.dump(1);
  return dir / "sim-protocols.json";
}

}  // namespace

TEST_CASE("dry run over real protocols: the plan of sim.json, the result within the noise", "[dry-run][loopback]") {
  const auto so = options("sim.json", "sim");
  auto po = options("sim-protocols.json", "protocols");
  const fs::path config_dir = fs::temp_directory_path() / ("gantry-dry-config-" + std::to_string(::getpid()));
  if (time_scale() > 1) po.config = edited_config(config_dir, time_scale());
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

// Hardware in the loop: both AZ axes on drives the project did not write (tests/drivers/
// pymodbus_az_drive.py, written from the AZ manual: rates in 0.001 kHz/s), each in its own process
// with its clock at the gantry's time scale; the simulation follows the positions the drivers read
// back ({"kind": "readback"}), so the simulated camera images where the foreign drives really are.
TEST_CASE("dry run with the AZ axes on independent pymodbus AZ drives: complete, error within the noise", "[dry-run][loopback][pymodbus]") {
  const double scale = time_scale();
  const int light_port = test::free_port(), cam_port = test::free_port();
  auto peer = [&](int port, int position_steps, const char* name) {
    return std::make_unique<test::Subprocess>(
        std::vector<std::string>{"/usr/bin/python3", std::string(GANTRY_SOURCE_DIR) + "/tests/drivers/pymodbus_az_drive.py", "--port",
                                 std::to_string(port), "--position", std::to_string(position_steps), "--time-scale",
                                 std::to_string(0.02 * scale), "--homing-speed-hz", "10000", "--lifetime", "900"},
        fs::temp_directory_path() / (std::string("pymodbus-hil-") + name + "-" + std::to_string(::getpid()) + ".log"));
  };
  auto light = peer(light_port, 37500, "light_az");  // sim-protocols.json's initial 37.5 deg at 1000 steps/deg
  auto cam = peer(cam_port, 0, "cam_az");
  REQUIRE(test::wait_for_port(light_port, 20));
  REQUIRE(test::wait_for_port(cam_port, 20));
  const fs::path config_dir = fs::temp_directory_path() / ("gantry-dry-hil-config-" + std::to_string(::getpid()));
  auto po = options("sim-protocols.json", "hil");
  po.config = edited_config(config_dir, scale, [&](nlohmann::json& c) {
    for (auto& a : c["axes"]) {
      const std::string name = a["name"];
      if (name != "light_az" && name != "cam_az") continue;
      auto& b = a["backend"];
      b.erase("rtu");
      b["tcp"] = "127.0.0.1:" + std::to_string(name == "light_az" ? light_port : cam_port);
      b["slave"] = 1;
      b["response_timeout_s"] = 0.5;
      c["simulation"]["peers"][name] = {{"kind", "readback"}};
    }
  });
  const auto so = options("sim.json", "hil-sim");
  const auto sim = gantry::daemon::dry_run(so);
  const auto hil = gantry::daemon::dry_run(po);
  INFO(hil.report.dump(1).substr(0, 3000));
  INFO("light_az peer: " << light->log().substr(0, 2000));
  REQUIRE(hil.complete);
  CHECK(hil.report["samples"].size() == 20);
  INFO("sim " << sim.mapped_rmse << " (noise-free " << sim.mapped_rmse_noise_free << "), hil " << hil.mapped_rmse << " (noise-free "
              << hil.mapped_rmse_noise_free << ")");
  CHECK(hil.mapped_rmse <= 1.25 * sim.mapped_rmse_noise_free + 0.01);
  CHECK(hil.mapped_rmse <= 1.25 * hil.mapped_rmse_noise_free + 0.01);
  for (const auto& f : hil.report["faults"]["recovered"]) CHECK_THAT(f.get<std::string>(), !Catch::Matchers::Contains("timeout"));
  fs::remove_all(so.out);
  fs::remove_all(po.out);
  fs::remove_all(config_dir);
}

// The camera behind a lossy link that resends (tests/drivers/gige_resend_relay.py at 127.0.0.2, the
// camera peer reached "via" it): 2 % of the stream's data packets lost; the packets Aravis finds
// missing are resent, a frame it gives up on (a frame's last packet lost: the frames here are of one
// or two packets) is triggered again by the driver, no measurement has to take a frame again; the
// result as on a clean link.
TEST_CASE("dry run with the camera behind a 2 % lossy link that resends: complete, no frame lost", "[dry-run][loopback][gige]") {
  const double scale = time_scale();
  test::Subprocess relay({"/usr/bin/python3", std::string(GANTRY_SOURCE_DIR) + "/tests/drivers/gige_resend_relay.py", "--listen", "127.0.0.2",
                          "--camera", "127.0.0.1", "--loss", "0.02", "--seed", "5", "--lifetime", "900"},
                         fs::temp_directory_path() / ("gige-resend-relay-dry-" + std::to_string(::getpid()) + ".log"));
  const fs::path config_dir = fs::temp_directory_path() / ("gantry-dry-lossy-config-" + std::to_string(::getpid()));
  auto po = options("sim-protocols.json", "lossy");
  // The sample regions as the scan asks for them (one packet each): the margin's larger windows put
  // more packets of each frame at risk, and whether a lost trailer is recovered is Aravis's to decide.
  po.config = edited_config(config_dir, scale, [](nlohmann::json& c) {
    c["simulation"]["peers"]["camera"]["via"] = "127.0.0.2";
    c["camera"]["backend"]["region_margin_px"] = 0;
  });
  const auto run = gantry::daemon::dry_run(po);
  INFO(run.report.dump(1).substr(0, 3000));
  INFO("relay: " << relay.log());
  REQUIRE(run.complete);
  const auto& cam = run.report["faults"]["camera"];
  INFO(cam.dump());
  CHECK(cam["resend_supported"] == true);
  CHECK(cam["packet_resend"] == true);
  CHECK(cam["resend_requests"].get<long>() > 0);
  CHECK(cam["packets_resent"].get<long>() > 0);
  CHECK(cam["retriggered"] == cam["incomplete"]);
  CHECK(run.report["faults"]["frames_retried"] == 0);
  CHECK(run.mapped_rmse <= 1.25 * run.mapped_rmse_noise_free + 0.01);
  fs::remove_all(po.out);
  fs::remove_all(config_dir);
}
