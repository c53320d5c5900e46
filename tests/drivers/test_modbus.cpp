#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>

#include "drivers/registers.h"
#include "modbus_rig.h"

using Catch::Matchers::Contains;
namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;
using test::ModbusRig;

namespace {

double elapsed_s(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST_CASE("registers: 32-bit words in both orders, counts to units with sign and home offset", "[modbus]") {
  using gantry::drivers::WordOrder;
  const auto hi = gantry::drivers::pack32(0x12345678u, WordOrder::high_first);
  CHECK(hi[0] == 0x1234);
  CHECK(hi[1] == 0x5678);
  const auto lo = gantry::drivers::pack32(0x12345678u, WordOrder::low_first);
  CHECK(lo[0] == 0x5678);
  CHECK(lo[1] == 0x1234);
  CHECK(gantry::drivers::unpack32(hi.data(), WordOrder::high_first) == 0x12345678u);
  CHECK(gantry::drivers::unpack32(lo.data(), WordOrder::low_first) == 0x12345678u);
  CHECK(gantry::drivers::as_signed(gantry::drivers::unpack32(gantry::drivers::pack32(static_cast<std::uint32_t>(-1234567), WordOrder::low_first).data(), WordOrder::low_first)) == -1234567);
  gantry::drivers::CountScale s{200, -1, 1000, 30};
  CHECK(s.to_units(1000) == 30);
  CHECK(s.to_units(0) == Approx(35));
  CHECK(*s.to_counts(35) == 0);
  CHECK(*s.to_counts(29.995) == 1001);  // rounded to whole counts
  CHECK(!s.to_counts(1e9));             // beyond 32 bits
}

TEST_CASE("modbus drives over TCP and RTU: home, move, read back, soft limits", "[modbus][loopback]") {
  const std::string family = GENERATE("az", "cia402");
  const std::string transport = GENERATE("tcp", "rtu");
  CAPTURE(family, transport);
  ModbusRig r(family, transport);
  auto& ax = *r.axis;
  REQUIRE(ax.connect());
  const auto refused = ax.start_move(10);
  REQUIRE(!refused);
  CHECK(refused.fault().kind == hw::FaultKind::not_ready);
  CHECK(refused.fault().device == "light_az");
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(60));
  CHECK(ax.state()->homed);
  REQUIRE(ax.start_move(90));
  CHECK(ax.state()->moving);
  REQUIRE(ax.wait_idle(60));
  const auto st = ax.state().value();
  CHECK(!st.moving);
  CHECK(std::abs(st.position - 90) < 0.05);
  CHECK(std::abs(r.motor->true_position() - 90) < 0.05);
  const auto out = ax.start_move(250);
  REQUIRE(!out);
  CHECK_THAT(out.fault().describe(), Contains("light_az: invalid argument: target 250.0000 outside the soft limits [-200.0000, 200.0000]"));
  const auto info = ax.info();
  REQUIRE(info);
  CHECK_THAT(info->link, Contains(transport == "tcp" ? "modbus tcp 127.0.0.1:" : "modbus rtu "));
  if (family == "cia402") CHECK_THAT(info->vendor, Contains("0x00000A55"));
}

TEST_CASE("modbus link faults: a lost reply, a bad frame, a dropped connection are retried", "[modbus][loopback]") {
  const std::string transport = GENERATE("tcp", "rtu");
  const auto fault = GENERATE(peers::LinkFault::no_reply, peers::LinkFault::bad_crc, peers::LinkFault::garbage,
                              peers::LinkFault::short_frame, peers::LinkFault::wrong_slave, peers::LinkFault::drop_connection);
  CAPTURE(transport, static_cast<int>(fault));
  if (fault == peers::LinkFault::wrong_slave && transport == "tcp") return;  // TCP: an exception (next test)
  ModbusRig r("az", transport);
  r.ready();
  const long retried = r.link->retried();
  r.server->inject(fault, 1);
  REQUIRE(r.axis->start_move(20));
  REQUIRE(r.axis->wait_idle(60));
  CHECK(std::abs(r.axis->state()->position - 20) < 0.05);
  CHECK(r.link->retried() > retried);
}

// The retry rule per exception code (modbus_link.cpp, Modbus Application Protocol v1.1b3 section 7):
// 04, 05, 06, 08, 0A, 0B are the drive asking for time or a gateway without its drive (retried);
// 01, 02, 03, 07 are a wrong request (reported at once).
TEST_CASE("modbus: an exception 04, 06 or 11 answered once is retried and the call succeeds", "[modbus][loopback]") {
  const auto fault = GENERATE(peers::LinkFault::server_failure, peers::LinkFault::busy, peers::LinkFault::wrong_slave);
  ModbusRig r("az", "tcp");
  r.ready();
  r.server->inject(fault, 1);
  const auto s = r.axis->state();
  INFO((s ? std::string("ok") : s.fault().describe()));
  CHECK(s);
  r.server->inject(fault, 1);
  CHECK(r.axis->start_move(3));
  CHECK(r.axis->wait_idle(30));
}

TEST_CASE("modbus link faults that persist end in a clear error within the link timeout", "[modbus][loopback]") {
  SECTION("illegal data address: the exception is reported at once, not retried") {
    ModbusRig r("az", "tcp");
    r.ready();
    r.server->inject(peers::LinkFault::illegal_address, 1);
    const auto s = r.axis->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::failed);
    CHECK_THAT(s.fault().describe(), Contains("light_az: failed: reading at register 0x007E: exception 2 (illegal data address)"));
  }
  SECTION("a drive that never answers is reported disconnected within (retries + 1) x response timeout") {
    const std::string transport = GENERATE("tcp", "rtu");
    ModbusRig r("az", transport);
    r.ready();
    r.server->inject(peers::LinkFault::no_reply, 100);
    const auto t0 = std::chrono::steady_clock::now();
    const auto s = r.axis->state();
    const double dt = elapsed_s(t0);
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::disconnected);
    CHECK_THAT(s.fault().message, Contains("no reply within 0.1 s in 3 attempts: drive off or link down"));
    CHECK(dt < 2 * 3 * 0.1);
  }
  SECTION("replies from the wrong slave, bad CRCs and garbage on RTU end in an error, not a wrong value") {
    const auto fault = GENERATE(peers::LinkFault::wrong_slave, peers::LinkFault::bad_crc, peers::LinkFault::garbage);
    ModbusRig r("az", "rtu");
    r.ready();
    r.server->inject(fault, 100);
    const auto s = r.axis->state();
    REQUIRE(!s);
    CHECK((s.fault().kind == hw::FaultKind::corrupt_data || s.fault().kind == hw::FaultKind::disconnected));
    CHECK_THAT(s.fault().message, Contains("in 3 attempts") || Contains("after 3 attempts"));
  }
  SECTION("TCP: a gateway that keeps answering exception 11 (no drive behind it) is a drive gone") {
    ModbusRig r("az", "tcp");
    r.ready();
    r.server->inject(peers::LinkFault::wrong_slave, 100);
    const auto s = r.axis->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::disconnected);
    CHECK_THAT(s.fault().message, Contains("exception 11 (gateway target device failed to respond) in 3 attempts: drive off or link down"));
  }
  SECTION("exceptions 04 and 06 that persist are reported with their code after the link's retries") {
    const auto fault = GENERATE(peers::LinkFault::server_failure, peers::LinkFault::busy);
    ModbusRig r("az", "tcp");
    r.ready();
    r.server->inject(fault, 100);
    const auto s = r.axis->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::failed);
    CHECK_THAT(s.fault().message, Contains(fault == peers::LinkFault::busy ? "exception 6 (slave device busy) after 3 attempts"
                                                                            : "exception 4 (slave device failure) after 3 attempts"));
  }
  SECTION("a driver configured for another slave id on an RTU bus gets no answer") {
    ModbusRig r("az", "rtu", {{"slave", 5}});
    const auto c = r.axis->connect();
    const auto s = r.axis->state();
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::disconnected);
    CHECK_THAT(s.fault().message, Contains("slave 5"));
  }
}

TEST_CASE("modbus drive alarms: read with the drive's code and text, refused moves, reset", "[modbus][loopback]") {
  const std::string family = GENERATE("az", "cia402");
  CAPTURE(family);
  ModbusRig r(family, "tcp");
  r.ready();
  r.drive->raise_alarm(family == "az" ? 0x30 : 0x2310);
  const auto st = r.axis->state().value();
  CHECK(st.alarm);
  CHECK_THAT(st.alarm_text, Contains(family == "az" ? "0x30 overload" : "0x2310 continuous overcurrent"));
  const auto refused = r.axis->start_move(10);
  REQUIRE(!refused);
  CHECK(refused.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(refused.fault().message, Contains("reset it first"));
  REQUIRE(r.axis->reset_alarm());
  CHECK(!r.axis->state()->alarm);
  REQUIRE(r.axis->start_move(10));
  REQUIRE(r.axis->wait_idle(60));
}

TEST_CASE("CiA 402: the profile is written once per enable, later moves write the target and the set-point only", "[modbus][loopback]") {
  ModbusRig r("cia402", "tcp");
  r.ready();
  auto requests_to_start = [&](double to) {
    const long before = r.server->requests();
    REQUIRE(r.axis->start_move(to));
    const long n = r.server->requests() - before;
    REQUIRE(r.axis->wait_idle(60));
    CHECK(std::abs(r.motor->true_position() - to) < 0.05);
    return n;
  };
  const long first = requests_to_start(20);
  const long second = requests_to_start(40);
  // The first after homing also sets the mode (6060h) and the profile (6081h, 6083h, 6084h) and takes
  // the controlword down; later the drive holds them: the target and the handshake only.
  CHECK(second == first - 5);
  CHECK(requests_to_start(10) == second);
  // After a fault reset (enable() again) nothing of what the drive holds is taken for granted.
  r.drive->raise_alarm(0x2310);
  REQUIRE(r.axis->reset_alarm());
  CHECK(requests_to_start(30) == first);
  CHECK(requests_to_start(35) == second);
}

TEST_CASE("modbus: a stalled move is an alarm with the drive's code, not a success", "[modbus][loopback]") {
  const std::string family = GENERATE("az", "cia402");
  CAPTURE(family);
  ModbusRig r(family, "tcp");
  r.ready();
  r.sim.world->faults().add({"light_az", gantry::sim::InjectedFault::stall, 1, 0});  // the next move of the simulated motor stalls
  REQUIRE(r.axis->start_move(120));
  const auto w = r.axis->wait_idle(60);
  REQUIRE(!w);
  CHECK(w.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(w.fault().message, Contains(family == "az" ? "0x10 excessive position deviation" : "0x8611 following error"));
}

TEST_CASE("modbus: a drive that stops off target is a following error against the commanded target", "[modbus][loopback]") {
  auto j = test::sim_config_json();
  j["axes"][0]["backend"]["positioning_error_sd"] = 2.0;  // the motor ends about 2 deg off
  ModbusRig r("az", "tcp", {}, j);
  r.ready();
  REQUIRE(r.axis->start_move(50));
  const auto w = r.axis->wait_idle(60);
  REQUIRE(!w);
  CHECK(w.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(w.fault().message, Contains("following error: stopped at") && Contains("from the target 50.0000"));
  // At time scale 0.02 a wait of 10 gantry s ends after 0.2 real s, before the drive's start time
  // (0.5 real s) has passed: a drive standing off target is still a following error, not a timeout.
  REQUIRE(r.axis->reset_alarm());
  REQUIRE(r.axis->start_homing());
  REQUIRE(r.axis->wait_idle(60));
  REQUIRE(r.axis->start_move(50));
  const auto fast = r.axis->wait_idle(10);
  REQUIRE(!fast);
  CHECK(fast.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(fast.fault().message, Contains("following error: stopped at"));
}

TEST_CASE("modbus: a wait shorter than the move times out, stop halts the drive from any state", "[modbus][loopback]") {
  const std::string family = GENERATE("az", "cia402");
  CAPTURE(family);
  ModbusRig r(family, "tcp");
  r.ready();
  REQUIRE(r.axis->start_move(-180));
  const auto w = r.axis->wait_idle(1.0);
  REQUIRE(!w);
  CHECK(w.fault().kind == hw::FaultKind::timeout);
  CHECK_THAT(w.fault().message, Contains("move not done after 1.0000 s"));
  REQUIRE(r.axis->stop());
  REQUIRE(r.axis->wait_idle(10));
  const auto st = r.axis->state().value();
  CHECK(!st.moving);
  CHECK(st.position < -5);
  CHECK(st.position > -170);
}

TEST_CASE("modbus: connect() after a dropped TCP connection reconnects", "[modbus][loopback]") {
  ModbusRig r("cia402", "tcp", {{"retries", 0}});
  r.ready();
  r.server->inject(peers::LinkFault::drop_connection, 1);
  const auto s = r.axis->state();
  REQUIRE(!s);
  CHECK(s.fault().kind == hw::FaultKind::disconnected);
  REQUIRE(r.axis->connect());
  const auto back = r.axis->state();
  REQUIRE(back);
  CHECK(back->homed);  // the drive kept its reference
}
