// CiA 402 (IEC 61800-7-201) over Modbus registers. The power state machine is driven by the
// controlword: shutdown 0x06 -> switch on 0x07 -> enable operation 0x0F, fault reset on the rising edge
// of bit 7. Statusword states (mask 0x6F, or 0x4F where bit 5 is "don't care"):
//   switch on disabled 0x40/0x4F, ready to switch on 0x21, switched on 0x23, operation enabled 0x27,
//   quick stop active 0x07, fault 0x08/0x4F.
// Profile position (mode 1): target, velocity and ramps written, then bit 4 (new set-point) rising with
// bit 5 (change immediately); the drive acknowledges with statusword bit 12 and reports bit 10 (target
// reached) when done, bit 13 on a following error. Homing (mode 6): bit 4 rising starts the method;
// bits 10 + 12 say homing attained, bit 13 a homing error. Halt is controlword bit 8.
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "drive_protocol.h"
#include "gantry/hw/clock.h"

namespace gantry::drivers {
namespace {

constexpr std::uint16_t kShutdown = 0x06, kSwitchOn = 0x07, kEnable = 0x0F, kFaultReset = 0x80;
constexpr std::uint16_t kNewSetPoint = 0x10, kChangeImmediately = 0x20, kHalt = 0x100;
constexpr double kHandshake_s = 1.0;  // real-time bound of one state transition or set-point handshake

enum class State { not_ready, switch_on_disabled, ready_to_switch_on, switched_on, operation_enabled, quick_stop, fault_reaction, fault };

State decode(std::uint32_t sw) {
  if ((sw & 0x4F) == 0x00) return State::not_ready;
  if ((sw & 0x4F) == 0x40) return State::switch_on_disabled;
  if ((sw & 0x6F) == 0x21) return State::ready_to_switch_on;
  if ((sw & 0x6F) == 0x23) return State::switched_on;
  if ((sw & 0x6F) == 0x27) return State::operation_enabled;
  if ((sw & 0x6F) == 0x07) return State::quick_stop;
  if ((sw & 0x4F) == 0x0F) return State::fault_reaction;
  return State::fault;
}

const char* state_name(State s) {
  switch (s) {
    case State::not_ready: return "not ready to switch on";
    case State::switch_on_disabled: return "switch on disabled";
    case State::ready_to_switch_on: return "ready to switch on";
    case State::switched_on: return "switched on";
    case State::operation_enabled: return "operation enabled";
    case State::quick_stop: return "quick stop active";
    case State::fault_reaction: return "fault reaction active";
    case State::fault: return "fault";
  }
  return "?";
}

class Cia402 final : public DriveProtocol {
 public:
  Cia402(ModbusLink& link, const RegisterMap& map) : link_(link), m_(map), c_(map.cia402) {}

  hw::Status enable() override {
    forget();
    const double end = hw::steady_now_s() + 3 * kHandshake_s;
    while (true) {
      auto sw = read(c_.statusword);
      if (!sw) return sw.fault();
      const State s = decode(sw.value());
      if (s == State::operation_enabled) return {};
      if (s == State::fault || s == State::fault_reaction)
        return hw::Fault{hw::FaultKind::alarm, link_device(), "drive in fault: " + m_.alarm_text(error_code())};
      std::uint16_t cw = kShutdown;
      if (s == State::ready_to_switch_on) cw = kSwitchOn;
      else if (s == State::switched_on) cw = kEnable;
      else if (s == State::quick_stop) cw = kEnable;
      if (auto w = control(cw); !w) return w;
      if (hw::steady_now_s() > end)
        return hw::Fault{hw::FaultKind::timeout, link_device(),
                         std::string("drive stays in state \"") + state_name(s) + "\" (statusword 0x" + hex(sw.value()) + ")"};
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  hw::Result<DriveStatus> status() override {
    auto v = read_values(link_, m_.word_order,
                         {c_.statusword, c_.modes_display, m_.position, m_.alarm_code, c_.following_error_actual});
    if (!v) return v.fault();
    const std::uint32_t sw = (*v)[0];
    const int mode = static_cast<int>(static_cast<std::int16_t>((*v)[1] & 0xffff));
    const State st = decode(sw);
    DriveStatus s;
    s.position_counts = as_signed((*v)[2]);
    s.alarm = st == State::fault || st == State::fault_reaction;
    s.alarm_code = (*v)[3];
    s.ready = st == State::operation_enabled;
    if (c_.following_error_actual.present()) s.following_error_counts = as_signed((*v)[4]);
    if (c_.bit_homed >= 0) s.homed = bit(sw, c_.bit_homed);
    const bool reached = bit(sw, 10);
    if (mode == c_.mode_homing) {
      // Homing status (bits 13, 12, 10): 000 in progress, 001 interrupted or not started, 010 attained
      // but not yet at rest, 011 completed, 1x0 / 1x1 error while moving / at rest.
      s.homing_error = bit(sw, 13);
      s.homing = !reached && !s.homing_error;
      if (reached && bit(sw, 12)) s.homed = true;
      s.moving = !reached;
    } else {
      s.moving = s.ready && !reached;
      s.in_position = reached && !bit(sw, 13);
    }
    return s;
  }

  hw::Status move(std::int32_t target, double speed_cps, double accel_cps2) override {
    if (auto s = set_mode(c_.mode_profile_position); !s) return s;
    if (auto s = write(c_.target_position, static_cast<std::uint32_t>(target)); !s) return s;
    // 6081h, 6083h, 6084h keep their values (IEC 61800-7-201, profile position mode: a set-point
    // takes the profile as it stands): written when they change, or after enable() or a failed write.
    if (auto s = write_once(c_.profile_velocity, scaled(speed_cps, m_.velocity_scale), velocity_); !s) return s;
    const std::uint32_t a = scaled(accel_cps2, m_.acceleration_scale);
    if (auto s = write_once(c_.profile_acceleration, a, acceleration_); !s) return s;
    if (auto s = write_once(c_.profile_deceleration, a, deceleration_); !s) return s;
    return set_point(kEnable | kChangeImmediately);
  }

  hw::Status home(int direction, double speed_cps, double accel_cps2) override {
    if (auto s = set_mode(c_.mode_homing); !s) return s;
    const int method = direction < 0 ? c_.homing_method_negative : c_.homing_method_positive;
    if (auto s = write(c_.homing_method, static_cast<std::uint32_t>(method)); !s) return s;
    if (c_.homing_speed.present())
      if (auto s = write(c_.homing_speed, scaled(speed_cps, m_.velocity_scale)); !s) return s;
    if (c_.homing_acceleration.present())
      if (auto s = write(c_.homing_acceleration, scaled(accel_cps2, m_.acceleration_scale)); !s)
        return s;
    if (auto s = control(kEnable); !s) return s;
    return control(kEnable | kNewSetPoint);
  }

  hw::Status stop() override { return control(kEnable | kHalt); }

  hw::Status reset_alarm() override {
    if (auto s = control(0); !s) return s;
    if (auto s = control(kFaultReset); !s) return s;
    if (auto s = control(0); !s) return s;
    return enable();
  }

 private:
  static std::uint32_t scaled(double v, double scale) {
    return static_cast<std::uint32_t>(std::max(1.0, std::round(std::abs(v) * scale)));
  }
  static std::string hex(std::uint32_t v) {
    char b[12];
    std::snprintf(b, sizeof b, "%04X", v);
    return b;
  }
  const std::string& link_device() const { return link_.device(); }
  hw::Result<std::uint32_t> read(const Register& r) {
    auto v = read_values(link_, m_.word_order, {r});
    if (!v) return v.fault();
    return (*v)[0];
  }
  std::uint32_t error_code() {
    auto v = read(m_.alarm_code);
    return v ? v.value() : 0;
  }
  // What the drive holds is unknown after a failed write: every cached value is written again.
  hw::Status write(const Register& r, std::uint32_t v) {
    auto s = write_value(link_, m_.word_order, r, v);
    if (!s) forget();
    return s;
  }
  hw::Status write_once(const Register& r, std::uint32_t v, std::optional<std::uint32_t>& held) {
    if (held == v) return {};
    if (auto s = write(r, v); !s) return s;
    held = v;
    return {};
  }
  void forget() {
    mode_ = -1;
    control_.reset();
    velocity_.reset();
    acceleration_.reset();
    deceleration_.reset();
  }
  hw::Status control(std::uint16_t cw) {
    if (auto s = write(c_.controlword, cw); !s) return s;
    control_ = cw;
    return {};
  }
  hw::Status set_mode(int mode) {
    if (mode_ == mode) return {};
    if (auto s = write(c_.modes_of_operation, static_cast<std::uint32_t>(mode)); !s) return s;
    mode_ = mode;
    return {};
  }
  // New set-point handshake: bit 4 up (from low: the controlword is written as `base` first unless
  // it is already), wait for the acknowledge (statusword bit 12), bit 4 down.
  hw::Status set_point(std::uint16_t base) {
    if (control_ != base)
      if (auto s = control(base); !s) return s;
    if (auto s = control(base | kNewSetPoint); !s) return s;
    const double end = hw::steady_now_s() + kHandshake_s;
    while (true) {
      auto sw = read(c_.statusword);
      if (!sw) return sw.fault();
      if (bit(sw.value(), 12)) break;
      if (decode(sw.value()) == State::fault)
        return hw::Fault{hw::FaultKind::alarm, link_device(), "drive in fault: " + m_.alarm_text(error_code())};
      if (hw::steady_now_s() > end)
        return hw::Fault{hw::FaultKind::timeout, link_device(), "set-point not acknowledged (statusword 0x" + hex(sw.value()) + ")"};
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return control(base);
  }

  ModbusLink& link_;
  const RegisterMap& m_;
  const Cia402Map& c_;
  // What this driver last wrote (unknown after enable() and a failed write): only changes are written.
  int mode_ = -1;
  std::optional<std::uint16_t> control_;
  std::optional<std::uint32_t> velocity_, acceleration_, deceleration_;
};

}  // namespace

std::unique_ptr<DriveProtocol> make_cia402_protocol(ModbusLink& link, const RegisterMap& map) {
  return std::make_unique<Cia402>(link, map);
}

}  // namespace gantry::drivers
