// Hostile values for the config fields the first contact with real hardware added (issue 31): each
// field gets a wrong type, a non-finite number, an astronomic value and one just outside its bound,
// and the error names the file, the JSON pointer and the bound. Legal values still parse.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <memory>

#include <nlohmann/json.hpp>

#include "brdf/analytic/generator.h"
#include "drivers/config/aravis_config.h"
#include "drivers/config/modbus_config.h"
#include "drivers/config/serial_config.h"
#include "gantry/config.h"
#include "peer_rig.h"
#include "sim/faults.h"
#include "sim/peers/peer_set.h"

using Catch::Matchers::Contains;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

nlohmann::json protocols_json() {
  std::ifstream in(test::config_dir() / "sim-protocols.json");
  return nlohmann::json::parse(in);
}

// The message of `f()`'s ConfigError, empty if it does not throw one.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const gantry::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string gantry_error(const nlohmann::json& j) {
  return error_of([&] { gantry::parse_gantry_config(j, "t.json"); });
}

// Reads /simulation/peers (and the backends they resolve) without opening anything.
std::string peers_error(const nlohmann::json& j) {
  return error_of([&] {
    const auto g = gantry::parse_gantry_config(j, "t.json");
    gantry::sim::peers::PeerSet(g, std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 5)),
                                nullptr, false);
  });
}

std::string faults_error(const nlohmann::json& j) {
  return error_of([&] { gantry::sim::FaultPlan(gantry::parse_gantry_config(j, "t.json"), 1); });
}

}  // namespace

TEST_CASE("/measurement/outage_budget_s: a number of seconds within [0, 600]", "[config][hostile]") {
  auto j = protocols_json();
  for (const nlohmann::json& v : {nlohmann::json(0), nlohmann::json(600)}) {
    j["measurement"]["outage_budget_s"] = v;
    CHECK(gantry_error(j).empty());
  }
  j["measurement"]["outage_budget_s"] = "10";
  CHECK_THAT(gantry_error(j), Contains("t.json: /measurement/outage_budget_s = \"10\": must be a number"));
  j["measurement"]["outage_budget_s"] = kNaN;
  CHECK_THAT(gantry_error(j), Contains("/measurement/outage_budget_s") && Contains("must be"));
  j["measurement"]["outage_budget_s"] = kInf;
  CHECK_THAT(gantry_error(j), Contains("/measurement/outage_budget_s") && Contains("must be finite"));
  j["measurement"]["outage_budget_s"] = 1e308;
  CHECK_THAT(gantry_error(j), Contains("/measurement/outage_budget_s = 1e+308: must lie within [0, 600]"));
  j["measurement"]["outage_budget_s"] = -1e-9;
  CHECK_THAT(gantry_error(j), Contains("/measurement/outage_budget_s") && Contains("must lie within [0, 600]"));
}

TEST_CASE("/camera/backend/packet_resend: true or false, nothing that looks like one", "[config][hostile]") {
  auto j = protocols_json();
  const auto error = [&] {
    return error_of([&] { gantry::drivers::config::parse_aravis_camera(gantry::ConfigNode(j["camera"]["backend"], "t.json", "/camera/backend")); });
  };
  CHECK(error().empty());
  CHECK(gantry::drivers::config::parse_aravis_camera(gantry::ConfigNode(j["camera"]["backend"], "t.json", "/camera/backend")).packet_resend);
  j["camera"]["backend"]["packet_resend"] = false;
  CHECK(error().empty());
  for (const nlohmann::json& v : {nlohmann::json("true"), nlohmann::json(1), nlohmann::json(nullptr), nlohmann::json::array({true})}) {
    j["camera"]["backend"]["packet_resend"] = v;
    CHECK_THAT(error(), Contains("t.json: /camera/backend/packet_resend = " + v.dump() + ": must be true or false"));
  }
}

TEST_CASE("/camera/backend/region_margin_px: whole pixels within [0, 4096]", "[config][hostile]") {
  auto j = protocols_json();
  const auto parse = [&] {
    return gantry::drivers::config::parse_aravis_camera(gantry::ConfigNode(j["camera"]["backend"], "t.json", "/camera/backend"));
  };
  CHECK(parse().region_margin_px == 32);
  j["camera"]["backend"].erase("region_margin_px");
  CHECK(parse().region_margin_px == 0);
  for (const nlohmann::json& v : {nlohmann::json(-1), nlohmann::json(4097), nlohmann::json(1e300), nlohmann::json(kNaN),
                                  nlohmann::json(2.5), nlohmann::json("32"), nlohmann::json::array({32}), nlohmann::json(nullptr)}) {
    j["camera"]["backend"]["region_margin_px"] = v;
    const std::string e = error_of([&] { parse(); });
    CAPTURE(v.dump(), e);
    CHECK_THAT(e, Contains("t.json: /camera/backend/region_margin_px"));
  }
  j["camera"]["backend"]["region_margin_px"] = 4097;
  CHECK_THAT(error_of([&] { parse(); }), Contains("4096"));
}

TEST_CASE("/direct_data/ranges of a register map: [min, max] of a 32-bit field", "[config][hostile]") {
  std::ifstream in(test::config_dir() / "drives/oriental-az.json");
  const auto az = nlohmann::json::parse(in);
  auto map = az;
  const auto error = [&] { return error_of([&] { gantry::drivers::config::parse_register_map(map, "az.json"); }); };
  CHECK(error().empty());
  const std::string bound = "must be [min, max], 0 <= min <= max <= 4294967295 (a 32-bit field)";
  for (const nlohmann::json& v : {nlohmann::json::array({5, 1}), nlohmann::json::array({-1, 10}), nlohmann::json::array({0, 1e12})}) {
    map = az;
    map["direct_data"]["ranges"]["speed"] = v;
    CHECK_THAT(error(), Contains("az.json: /direct_data/ranges/speed") && Contains(bound));
  }
  for (const nlohmann::json& v : {nlohmann::json("1..4000000"), nlohmann::json::array({1, 2, 3}), nlohmann::json::array({"1", 2}),
                                  nlohmann::json::array({0, kInf}), nlohmann::json::array({kNaN, 10})}) {
    map = az;
    map["direct_data"]["ranges"]["speed"] = v;
    CHECK_THAT(error(), Contains("az.json: /direct_data/ranges/speed") && Contains("must be an array of 2 finite numbers"));
  }
  map = az;
  map["direct_data"]["ranges"]["jerk"] = {0, 1};
  CHECK_THAT(error(), Contains("/direct_data/ranges/jerk: unknown key"));
  map = az;
  map["direct_data"]["ranges"]["current"] = {0, 500};  // below the operating current of 1000 (0.1 %)
  CHECK_THAT(error(), Contains("/direct_data/operating_current") && Contains("is outside /direct_data/ranges/current"));
}

TEST_CASE("/controllers/NAME/homing_command: \"auto\", \"$H\" or \"$H{axis}\"", "[config][hostile]") {
  auto c = protocols_json()["controllers"]["grbl0"];
  const auto error = [&] { return error_of([&] { gantry::drivers::config::parse_grbl_controller(gantry::ConfigNode(c, "t.json", "/controllers/grbl0")); }); };
  for (const char* v : {"auto", "$H", "$H{axis}"}) {
    c["homing_command"] = v;
    CHECK(error().empty());
  }
  c["homing_command"] = "$HX";  // an axis letter belongs to the axis's backend, not the controller
  CHECK_THAT(error(), Contains("t.json: /controllers/grbl0/homing_command = \"$HX\": must be one of: auto, $H, $H{axis}"));
  c["homing_command"] = "$H\n$X";  // a second line would be sent to the controller
  CHECK_THAT(error(), Contains("/controllers/grbl0/homing_command") && Contains("must be one of"));
  c["homing_command"] = 36;
  CHECK_THAT(error(), Contains("/controllers/grbl0/homing_command = 36: must be a string"));
}

TEST_CASE("/axes/N/backend/home_machine_position of a GRBL axis: finite machine millimetres within 1e6", "[config][hostile]") {
  auto b = protocols_json()["axes"][4]["backend"];
  const auto error = [&] { return error_of([&] { gantry::drivers::config::parse_grbl_axis(gantry::ConfigNode(b, "t.json", "/axes/4/backend")); }); };
  CHECK(error().empty());
  CHECK(gantry::drivers::config::parse_grbl_axis(gantry::ConfigNode(b, "t.json", "/axes/4/backend")).axis.scale.home_counts == -120);
  b["home_machine_position"] = 1e300;  // every target beyond any 32-bit or float machine position
  CHECK_THAT(error(), Contains("t.json: /axes/4/backend/home_machine_position = 1e+300: must lie within [-1e+06, 1e+06]"));
  b["home_machine_position"] = "-120";
  CHECK_THAT(error(), Contains("/axes/4/backend/home_machine_position = \"-120\": must be a number"));
  b["home_machine_position"] = kInf;
  CHECK_THAT(error(), Contains("/axes/4/backend/home_machine_position") && Contains("must be finite"));
}

TEST_CASE("GRBL peer options: single_axis_homing and settings ($N within 0 to 255, finite values)", "[config][hostile]") {
  auto j = protocols_json();
  auto& p = j["simulation"]["peers"]["grbl0"];
  p["single_axis_homing"] = true;
  p["settings"] = {{"110", 600}, {"22", 1}};
  CHECK(peers_error(j).empty());
  p["single_axis_homing"] = "yes";
  CHECK_THAT(peers_error(j), Contains("t.json: /simulation/peers/grbl0/single_axis_homing = \"yes\": must be true or false"));
  p["single_axis_homing"] = false;
  for (const std::string key : {"$110", "256", "-1", " 110", "+110", "110.0", "0110", ""}) {
    p["settings"] = {{key, 600}};
    const std::string where = key.empty() ? "/simulation/peers/grbl0/settings = {\"\":600}" : "/simulation/peers/grbl0/settings/" + key;
    CHECK_THAT(peers_error(j), Contains(where) && Contains("must be a GRBL setting number ($N, 0 to 255)"));
  }
  for (const nlohmann::json& v : {nlohmann::json("600"), nlohmann::json(kInf), nlohmann::json(1e300), nlohmann::json(-5)}) {
    p["settings"] = {{"110", v}};
    CHECK_THAT(peers_error(j), Contains("/simulation/peers/grbl0/settings/110"));
  }
  p["settings"] = {{"110", 1e300}};
  CHECK_THAT(peers_error(j), Contains("/simulation/peers/grbl0/settings/110 = 1e+300: must lie within [0, 1e+09]"));
  p["settings"] = 110;
  CHECK_THAT(peers_error(j), Contains("/simulation/peers/grbl0/settings"));
}

TEST_CASE("readback peers: nothing but the kind, and never over a device that names ${peer}", "[config][hostile]") {
  auto j = protocols_json();
  j["simulation"]["peers"]["light_az"] = {{"kind", "readback"}};
  CHECK_THAT(peers_error(j), Contains("t.json: /axes/0/backend: names \"${peer}\", but /simulation/peers/light_az is a readback peer"));
  j["axes"][0]["backend"]["tcp"] = "127.0.0.1:1502";
  CHECK(peers_error(j).empty());
  j["simulation"]["peers"]["light_az"]["sim"] = nlohmann::json::object();  // a readback peer simulates no drive
  CHECK_THAT(peers_error(j), Contains("/simulation/peers/light_az/sim: unknown key"));
  j["simulation"]["peers"]["light_az"] = {{"kind", "read_back"}};
  CHECK_THAT(peers_error(j), Contains("/simulation/peers/light_az/kind = \"read_back\": must be one of: modbus_drive, readback"));
  j["simulation"]["peers"]["light_az"] = {{"kind", 7}};
  CHECK_THAT(peers_error(j), Contains("/simulation/peers/light_az/kind = 7: must be a string"));
  j = protocols_json();
  j["simulation"]["peers"]["grbl0"] = {{"kind", "readback"}};
  CHECK_THAT(peers_error(j), Contains("/controllers/grbl0: names \"${peer}\", but /simulation/peers/grbl0 is a readback peer"));
}

TEST_CASE("/simulation/peers/camera/via: a loopback address other than the camera's own", "[config][hostile]") {
  auto j = protocols_json();
  auto& via = j["simulation"]["peers"]["camera"]["via"];
  via = "127.0.0.2";
  CHECK(peers_error(j).empty());
  for (const char* bad : {"127.0.0.1", "10.0.0.2", "localhost", "127.0.0.256", "127.0.0.2:3956", ""}) {
    via = bad;
    CHECK_THAT(peers_error(j), Contains("t.json: /simulation/peers/camera/via = \"" + std::string(bad) +
                                        "\": must be a loopback IPv4 address other than the camera's own 127.0.0.1"));
  }
  via = 2130706434;  // 127.0.0.2 as a number
  CHECK_THAT(peers_error(j), Contains("/simulation/peers/camera/via = 2130706434: must be a string"));
}

TEST_CASE("outage faults: duration_s within [0.001, 600] real seconds, only on kind outage", "[config][hostile]") {
  auto j = protocols_json();
  nlohmann::json fault = {{"device", "light_az"}, {"kind", "outage"}, {"at", 3}, {"duration_s", 2}};
  j["simulation"]["faults"] = {fault};
  CHECK(faults_error(j).empty());
  for (const nlohmann::json& v : {nlohmann::json("2"), nlohmann::json(kInf), nlohmann::json(kNaN), nlohmann::json(1e9), nlohmann::json(0),
                                  nlohmann::json(5e-324)}) {
    j["simulation"]["faults"][0]["duration_s"] = v;
    CHECK_THAT(faults_error(j), Contains("t.json: /simulation/faults/0/duration_s"));
  }
  j["simulation"]["faults"][0]["duration_s"] = 1e9;
  CHECK_THAT(faults_error(j), Contains("/simulation/faults/0/duration_s = 1000000000.0: must lie within [0.001, 600]"));
  j["simulation"]["faults"][0].erase("duration_s");
  CHECK_THAT(faults_error(j), Contains("/simulation/faults/0/duration_s: missing"));
  j["simulation"]["faults"][0]["kind"] = "stall";
  j["simulation"]["faults"][0]["duration_s"] = 2;
  CHECK_THAT(faults_error(j), Contains("/simulation/faults/0/duration_s = 2: belongs to kind \"outage\""));
  j["simulation"]["faults"][0]["kind"] = "outage";
  j["simulation"]["faults"][0]["device"] = "camera";
  CHECK_THAT(faults_error(j), Contains("/simulation/faults/0/kind = \"outage\": must be one of: dropped_frame, corrupt_frame, disconnect"));
  j["simulation"]["faults"][0] = fault;
  for (const nlohmann::json& at : {nlohmann::json(1e300), nlohmann::json(2.5), nlohmann::json(0), nlohmann::json(-1e300)}) {
    j["simulation"]["faults"][0]["at"] = at;
    CHECK_THAT(faults_error(j), Contains("/simulation/faults/0/at"));
  }
}
