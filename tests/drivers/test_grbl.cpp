#include <catch2/catch.hpp>

#include <chrono>
#include <map>
#include <thread>

#include "drivers/config/serial_config.h"
#include "drivers/grbl.h"
#include "drivers/grbl_protocol.h"
#include "grbl/grbl_controller.h"
#include "grbl_rig.h"
#include "sim/peers/grbl_peer.h"
#include "sim/peers/pty_pair.h"
#include "subprocess.h"

using Catch::Matchers::Contains;
using test::GrblRig;
namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;
namespace grbl = gantry::drivers::grbl;


TEST_CASE("grbl status reports: fields parsed, malformed ones refused with the reason", "[grbl]") {
  std::array<double, 6> wco{}, out{};
  std::string why;
  auto r = grbl::parse_status("<Idle|MPos:1.000,-2.500,3.250|Bf:15,128|FS:0,0|Pn:XZ>", &why, wco, &out);
  REQUIRE(r);
  CHECK(r->state == grbl::State::idle);
  CHECK(r->mpos[1] == -2.5);
  CHECK(*r->planner_blocks_free == 15);
  CHECK(*r->rx_bytes_free == 128);
  CHECK(r->pins == "XZ");
  r = grbl::parse_status("<Hold:1|WPos:1.000,2.000,3.000|WCO:10.000,0.000,-1.000>", &why, wco, &out);
  REQUIRE(r);
  CHECK(r->state == grbl::State::hold);
  CHECK(r->substate == 1);
  CHECK(r->mpos[0] == 11);
  CHECK(r->mpos[2] == 2);
  for (const char* bad : {"<Idle|FS:0,0>", "Idle|MPos:1,2,3", "<Flying|MPos:1,2,3>", "<Idle|MPos:1,x,3>", "<Idle|MPos:1,2,3|Bf:15>",
                          "<Run|MPos:1,2,3,4,5,6,7>", "<>", "<Idle|MPos>"}) {
    CAPTURE(bad);
    CHECK(!grbl::parse_status(bad, &why, wco, &out));
    CHECK(!why.empty());
  }
  CHECK(*grbl::parse_code("error:22", "error:") == 22);
  CHECK(!grbl::parse_code("error:2x", "error:"));
  CHECK(!grbl::parse_code("ALARM:", "ALARM:"));
  CHECK_THAT(grbl::alarm_text(1), Contains("hard limit"));
}

TEST_CASE("grbl settings lines of $$: number and value, other lines refused", "[grbl]") {
  const auto s = grbl::parse_setting("$110=500.000");
  REQUIRE(s);
  CHECK(s->first == 110);
  CHECK(s->second == 500);
  CHECK(grbl::parse_setting("$22=1")->second == 1);
  for (const char* bad : {"$X", "$110=", "$=5", "110=5", "$1a=5", "", "$1234567890=1", "$110=nan", "$110=inf", "$110=1e999"}) CHECK(!grbl::parse_setting(bad));
}

TEST_CASE("grbl errors: the retry rule per code (report.c's codes)", "[grbl]") {
  CHECK(grbl::error_kind(9) == hw::FaultKind::not_ready);   // locked out in alarm or jog: reset, home, retry
  CHECK(grbl::error_kind(8) == hw::FaultKind::not_ready);   // not idle
  CHECK(grbl::error_kind(15) == hw::FaultKind::invalid_argument);  // travel exceeded
  for (const int never : {1, 2, 3, 5, 20, 22, 33}) CHECK(grbl::error_kind(never) == hw::FaultKind::failed);
}

TEST_CASE("grbl: three axes on one link home and move, position read back from status reports", "[grbl][loopback]") {
  GrblRig r;
  REQUIRE(r.x->connect());
  const auto st0 = r.x->state();
  REQUIRE(st0);
  CHECK(!st0->alarm);  // locked for homing after power-up: not an alarm, not homed
  CHECK(!st0->homed);
  const auto refused = r.x->start_move(50);
  REQUIRE(!refused);
  CHECK(refused.fault().device == "tile_slide");
  CHECK(refused.fault().kind == hw::FaultKind::not_ready);
  CHECK_THAT(r.x->info()->model, Contains("Grbl 1.1h"));
  r.home(*r.x);
  REQUIRE(r.x->start_move(100));
  REQUIRE(r.x->wait_idle(60));
  CHECK(r.x->state()->position == Approx(100).margin(0.1));
  r.home(*r.y);
  r.home(*r.z);
  REQUIRE(r.y->start_move(45));
  REQUIRE(r.z->start_move(60));
  REQUIRE(r.y->wait_idle(60));
  REQUIRE(r.z->wait_idle(60));
  CHECK(r.y->state()->position == Approx(45).margin(0.05));
  CHECK(r.z->state()->position == Approx(60).margin(0.05));
  CHECK(r.x->state()->position == Approx(100).margin(0.1));
  const auto info = r.y->info();
  REQUIRE(info);
  CHECK_THAT(info->link, Contains("axis Y"));
  CHECK(r.peer->overflows() == 0);
}

TEST_CASE("grbl: a controller that reboots as the driver connects misses the first ?, is soft reset and comes up locked", "[grbl][loopback]") {
  GrblRig r;
  r.peer->inject(peers::GrblPeer::Fault::reboot, 3);  // deaf for 0.3 s, then its banner; the rig's reply timeout is 0.5 s
  const auto t0 = std::chrono::steady_clock::now();
  const auto c = r.x->connect();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO((c ? std::string("ok") : c.fault().describe()));
  REQUIRE(c);
  CHECK(dt >= 0.3);
  CHECK(dt < 0.5 + 3.0);  // the status wait, then the soft reset's banner (reset_timeout_s 3 s)
  CHECK(r.controller->garbage_lines() == 0);  // the boot's banner and message were understood
  const auto st = r.x->state();
  REQUIRE(st);
  CHECK(!st->alarm);
  CHECK(!st->homed);
  r.home(*r.x);
  REQUIRE(r.x->start_move(40));
  REQUIRE(r.x->wait_idle(60));
  CHECK(r.x->state()->position == Approx(40).margin(0.1));
}

TEST_CASE("grbl: streamed lines never overflow the controller's receive buffer", "[grbl][loopback]") {
  GrblRig r;
  r.home(*r.x);
  for (int i = 0; i < 60; ++i) REQUIRE(r.controller->send("G91 G1 X1.000 F3000", 'X', false, "tile_slide"));
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (r.controller->pending('X') || r.controller->status("tile_slide")->state != grbl::State::idle) {
    REQUIRE(std::chrono::steady_clock::now() < end);
    REQUIRE(r.controller->pump(0.01, "tile_slide"));
  }
  CHECK(!r.controller->take_error('X'));
  CHECK(r.peer->overflows() == 0);
  CHECK(r.x->state()->position == Approx(60).margin(0.1));
}

TEST_CASE("grbl: errors and alarms are faults with GRBL's words, alarm reset and re-homing recover", "[grbl][loopback]") {
  SECTION("error:N to a command") {
    GrblRig r("auto", {true, {{22, 0}}});  // homing cycle disabled ($22=0): GRBL answers $H with error:5
    REQUIRE(r.x->connect());
    REQUIRE(r.x->start_homing());
    const auto w = r.x->wait_idle(10);
    REQUIRE(!w);
    CHECK_THAT(w.fault().describe(), Contains("tile_slide: failed: error:5 (homing cycle is not enabled via settings) in reply to \"$HX\""));
  }
  SECTION("ALARM:1 in a move") {
    GrblRig r;
    r.home(*r.x);
    REQUIRE(r.x->start_move(110));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    r.peer->inject(peers::GrblPeer::Fault::hard_limit);
    const auto w = r.x->wait_idle(60);
    REQUIRE(!w);
    CHECK(w.fault().kind == hw::FaultKind::alarm);
    CHECK_THAT(w.fault().message, Contains("ALARM:1"));
    const auto st = r.x->state().value();
    CHECK(st.alarm);
    CHECK_THAT(st.alarm_text, Contains("hard limit triggered"));
    CHECK(!st.homed);
    REQUIRE(r.x->reset_alarm());
    CHECK(!r.x->state()->alarm);
    CHECK(!r.x->start_move(10));  // not homed after the alarm
    r.home(*r.x);
    REQUIRE(r.x->start_move(10));
    REQUIRE(r.x->wait_idle(60));
  }
}

TEST_CASE("grbl: stop is a feed hold and a soft reset that keeps the position and the home", "[grbl][loopback]") {
  GrblRig r;
  r.home(*r.x);
  REQUIRE(r.x->start_move(120));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  REQUIRE(r.x->stop());
  const auto st = r.x->state().value();
  CHECK(!st.moving);
  CHECK(!st.alarm);
  CHECK(st.homed);
  CHECK(st.position > 1);
  CHECK(st.position < 119);
  REQUIRE(r.x->wait_idle(5));
  REQUIRE(r.x->start_move(5));
  REQUIRE(r.x->wait_idle(60));
}

TEST_CASE("grbl: garbage, malformed reports, a lost ok and silence are errors or timeouts, never hangs", "[grbl][loopback]") {
  GrblRig r;
  r.home(*r.x);
  SECTION("a line of noise is skipped") {
    r.peer->inject(peers::GrblPeer::Fault::garbage_line);
    REQUIRE(r.x->start_move(30));
    REQUIRE(r.x->wait_idle(60));
    CHECK(r.controller->garbage_lines() >= 1);
  }
  SECTION("a status report with missing fields") {
    r.peer->inject(peers::GrblPeer::Fault::malformed_status);
    const auto s = r.x->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::corrupt_data);
    CHECK_THAT(s.fault().message, Contains("no MPos or WPos"));
    CHECK(r.x->state());
  }
  SECTION("an ok that never comes: the wait times out, stop clears the stream") {
    r.peer->inject(peers::GrblPeer::Fault::swallow_ok);
    REQUIRE(r.x->start_move(20));
    const auto w = r.x->wait_idle(2);
    REQUIRE(!w);
    CHECK(w.fault().kind == hw::FaultKind::timeout);
    REQUIRE(r.x->stop());
    REQUIRE(r.x->start_move(25));
    REQUIRE(r.x->wait_idle(60));
  }
  SECTION("a controller that stops answering is reported disconnected within the reply timeout") {
    r.peer->inject(peers::GrblPeer::Fault::hang, 20);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto t0 = std::chrono::steady_clock::now();
    const auto s = r.x->state();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::disconnected);
    CHECK(dt < 2 * 0.5);
  }
}

TEST_CASE("serial: libserialport refuses a pseudo-terminal and says to use termios", "[serial][loopback]") {
  peers::TempDir dir("gantry-serial");
  peers::PtyPair pty(dir.path(), "port");
  gantry::drivers::SerialOptions o;
  o.device = pty.device().string();
  auto link = gantry::drivers::make_serial_link(o, "light");
  const auto s = link->open();
  REQUIRE(!s);
  CHECK(s.fault().device == "light");
  CHECK_THAT(s.fault().message, Contains("\"backend\": \"termios\""));
  o.backend = gantry::drivers::SerialBackend::termios;
  auto t = gantry::drivers::make_serial_link(o, "light");
  REQUIRE(t->open());
  const auto nothing = t->read_some(0.05);
  REQUIRE(!nothing);
  CHECK(nothing.fault().kind == hw::FaultKind::timeout);
}

// Stock GRBL 1.1h (gnea/grbl v1.1h, system.c and report.c): no single-axis homing unless built with
// HOMING_SINGLE_AXIS_COMMANDS, which [OPT:...] of $I shows as 'H'; settings by $$.
TEST_CASE("grbl: homing follows the build ($H on stock 1.1h, $HX where $I shows H)", "[grbl][loopback]") {
  SECTION("stock build: auto homes with $H, every axis of the controller") {
    GrblRig r("auto", {});
    r.home(*r.x);
    CHECK(r.controller->build_options().find('H') == std::string::npos);
    CHECK(r.x->state()->homed);
    CHECK(r.y->state()->homed);  // $H homed the whole controller
    CHECK(r.z->state()->homed);
  }
  SECTION("stock build: an explicit $H{axis} is refused before it is sent, naming the setting") {
    GrblRig r("$H{axis}", {});
    REQUIRE(r.x->connect());
    const auto s = r.x->start_homing();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::invalid_argument);
    CHECK_THAT(s.fault().message, Contains("needs single-axis homing, which this GRBL build lacks ([OPT:V] has no H)"));
    CHECK_THAT(s.fault().message, Contains("/controllers/grbl0/homing_command"));
  }
  SECTION("single-axis build: auto homes one axis with $HX") {
    GrblRig r("auto", {true, {}});
    r.home(*r.x);
    CHECK(r.controller->build_options() == "VH");
    CHECK(r.x->state()->homed);
    CHECK(!r.y->state()->homed);
  }
}

TEST_CASE("grbl: $$ gives the controller's own limits in the axis's units", "[grbl][loopback]") {
  GrblRig r("auto", {true, {{110, 1200}, {120, 80}, {22, 1}}});
  REQUIRE(r.x->connect());
  const auto l = r.x->device_limits();
  REQUIRE(l);
  std::map<hw::DeviceLimit::Quantity, hw::DeviceLimit> by;
  for (const auto& d : *l) by[d.quantity] = d;
  using Q = hw::DeviceLimit::Quantity;
  REQUIRE(by.size() == 6);
  // The emulator reports the $23 bit and $27 with which a stock build would home where the config says.
  CHECK(by[Q::home_position].value == Approx(r.x->spec().home_position));
  CHECK(by[Q::home_direction].value == r.x->spec().home_direction);
  CHECK(by[Q::max_velocity].value == Approx(20));  // 1200 mm/min at 1 machine unit per mm
  CHECK(by[Q::max_velocity].setting == "$110");
  CHECK(by[Q::max_velocity].device_unit == "mm/min");
  CHECK(by[Q::acceleration].value == Approx(80));
  CHECK(by[Q::travel].setting == "$130");
  CHECK(by[Q::travel].value == Approx(r.x->spec().max - r.x->spec().min + 1));  // the travel and $27=1 of pull-off
  CHECK(by[Q::homing_enabled].value == 1);
  const auto ly = r.y->device_limits();
  REQUIRE(ly);
  bool y_rate = false;
  for (const auto& d : *ly) y_rate = y_rate || (d.quantity == Q::max_velocity && d.setting == "$111");
  CHECK(y_rate);
}

TEST_CASE("grbl: the controller moves at min(F, $110) and a plain stop keeps the home", "[grbl][loopback]") {
  SECTION("a max rate below the config's speed makes the move slower than planned: it times out") {
    // tile_slide: 50 mm/s asked (F3000), $110=300 mm/min: 5 mm/s, 20 times slower.
    GrblRig r("auto", {true, {{110, 300}}});
    r.home(*r.x);
    REQUIRE(r.x->start_move(60));
    const double planned_s = 60.0 / 50 + 50.0 / 200;
    const auto w = r.x->wait_idle(4 * planned_s);
    REQUIRE(!w);
    CHECK(w.fault().kind == hw::FaultKind::timeout);
  }
  SECTION("after a stop and an alarm reset that finds no alarm, the axis is still homed") {
    GrblRig r;
    r.home(*r.x);
    REQUIRE(r.x->start_move(100));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    REQUIRE(r.x->stop());
    REQUIRE(r.x->wait_idle(10));
    REQUIRE(r.x->reset_alarm());
    CHECK(r.x->state()->homed);
    REQUIRE(r.x->start_move(10));  // no homing needed
    REQUIRE(r.x->wait_idle(30));
  }
}

// A stock GRBL 1.1h written from GRBL's documents alone (grbl_stock_peer.py, in a process of its own
// on a socat pty pair), with `settings` over its defaults, and the driver's tile_slide on its X axis
// at `home_machine_position`.
struct StockGrbl {
  test::SimRig sim;
  peers::TempDir dir{"gantry-grbl-stock"};
  peers::PtyPair pty{dir.path(), "grbl"};
  test::Subprocess peer;
  std::shared_ptr<gantry::drivers::GrblController> controller;
  std::unique_ptr<hw::Axis> x;
  StockGrbl(const std::vector<std::string>& settings, double home_machine_position)
      : peer(args(pty.peer().string(), settings), std::filesystem::temp_directory_path() / "grbl-stock-peer.log") {
    const nlohmann::json c = {{"type", "grbl"},
                              {"serial", {{"device", pty.device().string()}, {"baud", 115200}, {"backend", "termios"}}},
                              {"reply_timeout_s", 1.0}};
    controller = gantry::drivers::make_grbl_controller(
        gantry::drivers::config::parse_grbl_controller(gantry::ConfigNode(c, "test.json", "/controllers/grbl0")), "grbl0");
    const nlohmann::json p = {{"type", "grbl"}, {"controller", "grbl0"}, {"axis", "X"}, {"home_machine_position", home_machine_position}};
    const auto a = gantry::drivers::config::parse_grbl_axis(gantry::ConfigNode(p, "test.json", "/axes/4/backend"));
    x = gantry::drivers::make_grbl_axis(sim.config.axis("tile_slide"), a.axis, controller, std::make_shared<hw::SteadyClock>());
  }
  static std::vector<std::string> args(const std::string& tty, const std::vector<std::string>& settings) {
    std::vector<std::string> a = {"/usr/bin/python3", std::string(GANTRY_SOURCE_DIR) + "/tests/drivers/grbl_stock_peer.py", "--tty", tty,
                                  "--lifetime", "120"};
    for (const auto& s : settings) a.insert(a.end(), {"--setting", s});
    return a;
  }
  hw::Status connect() {
    return test::connect_when_ready([&] { return x->connect(); });  // until the peer has opened its end
  }
  std::map<hw::DeviceLimit::Quantity, hw::DeviceLimit> limits() {
    std::map<hw::DeviceLimit::Quantity, hw::DeviceLimit> by;
    const auto l = x->device_limits();
    REQUIRE(l);
    for (const auto& d : *l) by[d.quantity] = d;
    return by;
  }
};

// Stock settings for tile_slide ([0, 120] mm, homed at 0 toward negative): X homes toward negative
// ($23=1), pulls off 1 mm ($27), and the stock build then sets the machine position to -$130+$27 =
// -120: the config's home_machine_position. Soft limits on ($20=1): machine space is [-121, 0].
const std::vector<std::string> kStockTileSlide = {"23=1", "27=1", "130=121", "20=1"};

// Identity, $H homing (no single-axis homing in a stock build), a move at F, the status reports, $$
// limits and where homing lands, a feed hold and reset that keep the home.
TEST_CASE("grbl against an independent stock GRBL 1.1h (Python, from GRBL's documents)", "[grbl][loopback]") {
  StockGrbl g(kStockTileSlide, -120);
  auto& x = g.x;
  INFO(g.peer.log());
  REQUIRE(g.connect());
  CHECK_THAT(x->info()->model, Contains("Grbl 1.1h"));
  CHECK(g.controller->build_options() == "V");
  CHECK(!x->state()->homed);
  REQUIRE(x->start_homing());  // $H: a stock build would answer $HX with error:3
  const auto homed = x->wait_idle(20);
  INFO((homed ? std::string("ok") : homed.fault().describe()));
  REQUIRE(homed);
  CHECK(x->state()->homed);
  CHECK(x->state()->position == Approx(0).margin(0.01));
  REQUIRE(x->start_move(60));
  const auto moved = x->wait_idle(20);
  INFO((moved ? std::string("ok") : moved.fault().describe()));
  REQUIRE(moved);
  CHECK(x->state()->position == Approx(60).margin(0.01));
  auto by = g.limits();
  using Q = hw::DeviceLimit::Quantity;
  CHECK(by[Q::max_velocity].value == Approx(50));  // $110=3000 mm/min
  CHECK(by[Q::travel].value == Approx(121));
  CHECK(by[Q::home_position].value == Approx(0));  // -120 machine, read through home_machine_position -120
  CHECK(by[Q::home_position].device_value == "machine position -120 mm (-$130+$27)");
  CHECK(by[Q::home_direction].value == -1);
  REQUIRE(x->start_move(110));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  REQUIRE(x->stop());  // feed hold, Hold:0, soft reset: the position and the home are kept
  REQUIRE(x->wait_idle(10));
  const double stopped = x->state()->position;
  CHECK(stopped > 60);
  CHECK(stopped < 110);
  REQUIRE(x->reset_alarm());
  CHECK(x->state()->homed);
  REQUIRE(x->start_move(20));
  REQUIRE(x->wait_idle(20));
  CHECK(x->state()->position == Approx(20).margin(0.01));
  REQUIRE(x->start_move(120));  // machine 0: the edge of the soft limits, still inside
  REQUIRE(x->wait_idle(20));
}

// A config whose home_machine_position is not where the stock build's homing lands: every target is
// 120 mm off in machine space. The device's own settings say so before anything moves, and with soft
// limits on, GRBL stops the first move that leaves its machine space with ALARM:2.
TEST_CASE("grbl: a home_machine_position the device's homing contradicts is named, and its soft limit ends the move", "[grbl][loopback]") {
  StockGrbl g(kStockTileSlide, 0);
  auto& x = g.x;
  INFO(g.peer.log());
  REQUIRE(g.connect());
  auto by = g.limits();
  using Q = hw::DeviceLimit::Quantity;
  CHECK(by[Q::home_position].value == Approx(-120));
  CHECK(by[Q::home_position].remedy == "backend/home_machine_position = -120");
  REQUIRE(x->start_homing());
  REQUIRE(x->wait_idle(20));
  CHECK(x->state()->position == Approx(-120).margin(0.01));  // what the wrong scale makes of machine -120
  // Within the axis's [0, 120] by the config, machine +10 for GRBL: outside [-121, 0].
  const auto s = x->start_move(10);
  const auto w = s ? x->wait_idle(20) : s;
  REQUIRE(!w);
  CHECK(w.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(w.fault().describe(), Contains("ALARM:2"));
  CHECK(!x->state()->homed);
  // A stock build lands the direction by $23: clear it and the search runs the other way.
  StockGrbl h({"23=0", "27=1", "130=121"}, 0);
  REQUIRE(h.connect());
  auto hy = h.limits();
  CHECK(hy[Q::home_direction].value == 1);
  CHECK(hy[Q::home_direction].remedy == "set bit 0 (X) of $23");
  CHECK(hy[Q::home_position].value == Approx(-1));  // -$27
}
