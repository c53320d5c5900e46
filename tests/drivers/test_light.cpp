#include <catch2/catch.hpp>

#include "drivers/config/light_config.h"
#include "drivers/serial_light.h"
#include "light_rig.h"
#include "sim/peers/light_peer.h"
#include "sim/peers/pty_pair.h"
#include "sim/sim_light.h"
#include "subprocess.h"

#include <chrono>
#include <thread>

using Catch::Matchers::Contains;
using test::LightRig;
namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;


TEST_CASE("serial light: identity, on/off, intensity, warm-up time and state through the line protocol", "[light][loopback]") {
  LightRig r;
  REQUIRE(r.light->connect());
  const auto info = r.light->info();
  REQUIRE(info);
  CHECK(info->vendor == "GANTRY-SIM");
  CHECK(info->model == "LED-200");
  CHECK(info->serial == "SN0001");
  CHECK(!r.light->state()->on);
  REQUIRE(r.light->set_intensity(0.75));
  REQUIRE(r.light->set_on(true));
  r.sim.world->clock().wait_s(10);
  const auto st = r.light->state().value();
  CHECK(st.on);
  CHECK(st.intensity == Approx(0.75));
  CHECK(st.on_time_s >= 10);
  CHECK(st.lamp_ok);
  const auto bad = r.light->set_intensity(1.5);
  REQUIRE(!bad);
  CHECK_THAT(bad.fault().describe(), Contains("light: invalid argument: intensity 1.5000 outside (0, 1]"));
  REQUIRE(r.light->set_on(false));
  CHECK(!r.light->state()->on);
  CHECK(r.light->state()->on_time_s == 0);
}

TEST_CASE("serial light: a failed lamp is reported with the controller's fault, refusals with their code", "[light][loopback]") {
  LightRig r;
  REQUIRE(r.light->connect());
  REQUIRE(r.light->set_on(true));
  r.sim.world->faults().add({"light", gantry::sim::InjectedFault::failure, 0, 1.0});  // the lamp dies at the next look
  const auto st = r.light->state().value();
  CHECK(!st.lamp_ok);
  CHECK_THAT(st.fault_text, Contains("lamp open circuit"));
  const auto on = r.light->set_on(true);
  REQUIRE(!on);
  CHECK(on.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(on.fault().message, Contains("\"OUT 1\" refused: error 1 (lamp open circuit)"));
}

// A second controller, written from the prose of led-controller.json's description alone
// (light_line_peer.py, a process of its own on a socat pty pair): the driver reads its identity, sets
// the level in percent, switches it, reads the time since switch-on, and reports its lamp failure.
struct IndependentLight {
  test::SimRig sim;
  peers::TempDir dir{"gantry-light-independent"};
  peers::PtyPair pty{dir.path(), "light"};
  test::Subprocess peer;
  std::unique_ptr<hw::Light> light;
  explicit IndependentLight(std::vector<std::string> extra = {})
      : peer(args(pty.peer().string(), std::move(extra)), std::filesystem::temp_directory_path() / "light-line-peer.log") {
    const nlohmann::json p = {{"type", "serial-light"},
                              {"serial", {{"device", pty.device().string()}, {"backend", "termios"}}},
                              {"protocol", "lights/led-controller.json"},
                              {"reply_timeout_s", 0.5}};
    const auto c = gantry::drivers::config::parse_serial_light(gantry::ConfigNode(p, "test.json", "/light/backend"), test::config_dir());
    light = gantry::drivers::make_serial_light(c.options, c.protocol, std::make_shared<hw::SteadyClock>());
  }
  static std::vector<std::string> args(const std::string& tty, std::vector<std::string> extra) {
    std::vector<std::string> a = {"/usr/bin/python3", std::string(GANTRY_SOURCE_DIR) + "/tests/drivers/light_line_peer.py", "--tty", tty,
                                  "--lifetime", "60"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  hw::Status connect() {
    return test::connect_when_ready([&] { return light->connect(); });  // until the peer has opened its end
  }
};

TEST_CASE("serial light against an independent controller (Python, from the protocol's prose)", "[light][loopback]") {
  IndependentLight r;
  INFO(r.peer.log());
  REQUIRE(r.connect());
  const auto info = r.light->info();
  REQUIRE(info);
  CHECK(info->vendor == "INDEPENDENT-LIGHTS");
  CHECK(info->model == "LX-9");
  CHECK(info->serial == "LX9-0007");
  CHECK(info->firmware == "2.4.1");
  CHECK(!r.light->state()->on);
  REQUIRE(r.light->set_intensity(0.425));  // LEVEL 42.5: the description's percent, one decimal
  CHECK(r.light->state()->intensity == Approx(0.425));
  REQUIRE(r.light->set_on(true));
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const auto st = r.light->state().value();
  CHECK(st.on);
  CHECK(st.on_time_s >= 1.0);
  CHECK(st.lamp_ok);
  REQUIRE(!r.light->set_intensity(1.5));  // refused before it reaches the controller
  CHECK(r.light->state()->intensity == Approx(0.425));
  REQUIRE(r.light->set_on(false));
  CHECK(!r.light->state()->on);
}

TEST_CASE("serial light: the independent controller's lamp failure is its fault code and its refusal", "[light][loopback]") {
  IndependentLight r({"--fail-after", "0.5"});
  INFO(r.peer.log());
  REQUIRE(r.connect());
  REQUIRE(r.light->set_on(true));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const auto st = r.light->state().value();
  CHECK(!st.lamp_ok);
  CHECK(!st.on);
  CHECK_THAT(st.fault_text, Contains("lamp open circuit"));
  const auto on = r.light->set_on(true);
  REQUIRE(!on);
  CHECK(on.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(on.fault().message, Contains("\"OUT 1\" refused: error 1 (lamp open circuit)"));
}

TEST_CASE("serial light: lost, garbled and incomplete replies are retried, then reported", "[light][loopback]") {
  LightRig r;
  REQUIRE(r.light->connect());
  SECTION("one lost reply") {
    r.peer.inject(peers::LightPeer::Fault::no_reply);
    REQUIRE(r.light->state());
  }
  SECTION("one garbled reply") {
    r.peer.inject(peers::LightPeer::Fault::garbage_reply);
    REQUIRE(r.light->set_on(true));
  }
  SECTION("a status without its fields, every time") {
    r.peer.inject(peers::LightPeer::Fault::malformed_status, 5);
    const auto s = r.light->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::corrupt_data);
    CHECK_THAT(s.fault().message, Contains("unexpected reply \"STAT OUT=0 LEVEL=100.0\" to \"STAT?\"") && Contains("after 2 attempts"));
  }
  SECTION("silence") {
    r.peer.inject(peers::LightPeer::Fault::no_reply, 5);
    const auto s = r.light->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::disconnected);
    CHECK_THAT(s.fault().message, Contains("no reply to \"STAT?\" within 0.30 s"));
  }
}

TEST_CASE("light protocol descriptions: errors name the file, the pointer and the problem", "[light]") {
  const auto dir = std::filesystem::temp_directory_path() / "gantry-light-protocol-test";
  std::filesystem::create_directories(dir);
  auto j = nlohmann::json::parse(std::ifstream(test::config_dir() / "lights/led-controller.json"));
  auto error = [&](const nlohmann::json& doc) -> std::string {
    std::ofstream(dir / "p.json") << doc.dump();
    try {
      gantry::drivers::config::read_light_protocol(dir / "p.json");
    } catch (const gantry::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  CHECK(error(j).empty());
  auto k = j;
  k["commands"]["status"]["reply"] = "^STAT ([01]";
  CHECK_THAT(error(k), Contains("/commands/status/reply") && Contains("not a valid regular expression"));
  k = j;
  k["commands"]["intensity"]["send"] = "LEVEL";
  CHECK_THAT(error(k), Contains("/commands/intensity/send") && Contains("{percent}"));
  k = j;
  k["status_fields"]["on"] = 0;
  CHECK_THAT(error(k), Contains("/status_fields/on = 0: must lie within [1, 99]"));
  k = j;
  k["commands"].erase("off");
  CHECK_THAT(error(k), Contains("/commands/off: missing"));
  std::filesystem::remove_all(dir);
}
