#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "drivers/config/serial_config.h"
#include "drivers/grbl.h"
#include "drivers/grbl_protocol.h"
#include "grbl/grbl_controller.h"
#include "grbl_rig.h"
#include "sim/peers/grbl_peer.h"
#include "sim/peers/pty_pair.h"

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
    GrblRig r("$HQ{axis}");
    REQUIRE(r.x->connect());
    REQUIRE(r.x->start_homing());
    const auto w = r.x->wait_idle(10);
    REQUIRE(!w);
    CHECK_THAT(w.fault().describe(), Contains("tile_slide: failed: error:3 (Grbl '$' system command was not recognized or supported) in reply to \"$HQX\""));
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
