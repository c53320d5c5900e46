// A CiA 402 drive with its objects in a holding-register block at 0x0100 (IEC 61800-7-201 state
// machine, profile position mode 1 and homing mode 6; 32-bit objects upper word first).
#include <algorithm>
#include <cmath>

#include "register_words.h"
#include "sim/peers/drive_peers.h"

namespace gantry::sim::peers {
namespace {

constexpr int kControl = 0x0100, kStatus = 0x0101, kMode = 0x0102, kModeDisplay = 0x0103, kPositionActual = 0x0104,
              kTarget = 0x0106, kVelocity = 0x0108, kAcceleration = 0x010A, kDeceleration = 0x010C, kHomingSpeed = 0x0110,
              kHomingAcceleration = 0x0112, kErrorCode = 0x0114, kFollowingError = 0x0116, kVendor = 0x0120,
              kProduct = 0x0122, kRevision = 0x0124, kSerial = 0x0126;
constexpr int kCia402Registers = 0x0140;
constexpr int kModeProfilePosition = 1, kModeHoming = 6;
constexpr std::uint32_t kErrorFollowing = 0x8611, kErrorLimit = 0x8612, kErrorParameter = 0x6320;


enum class DriveState { switch_on_disabled, ready_to_switch_on, switched_on, operation_enabled, quick_stop, fault };

class Cia402Drive final : public DrivePeer {
 public:
  Cia402Drive(std::shared_ptr<SimAxis> axis, hw::CountScale scale) : DrivePeer(std::move(axis), scale) {}

  int register_count() const override { return kCia402Registers; }

  void raise_alarm(std::uint32_t code) override {
    std::lock_guard lock(mutex_);
    axis_->stop().ok();
    error_ = code;
    state_ = DriveState::fault;
  }

  void refresh(std::uint16_t* r) override {
    std::lock_guard lock(mutex_);
    auto st = axis_->state();
    if (!st) return;
    if (st->alarm && state_ != DriveState::fault) {
      error_ = kErrorFollowing;
      homing_error_ = homing_;
      state_ = DriveState::fault;
    }
    put32(r, kPositionActual, static_cast<std::uint32_t>(scale_.to_counts(st->position).value_or(0)));
    const double fe = state_ == DriveState::fault && error_ == kErrorFollowing ? std::abs(st->target - st->position) : 0.0;
    put32(r, kFollowingError, static_cast<std::uint32_t>(std::lround(fe * scale_.counts_per_unit)));
    r[kErrorCode] = static_cast<std::uint16_t>(error_);
    r[kModeDisplay] = r[kMode];
    put32(r, kVendor, 0x00000A55);
    put32(r, kProduct, 0x00402001);
    put32(r, kRevision, 0x00010002);
    put32(r, kSerial, 402001);
    std::uint16_t sw = 0;
    switch (state_) {
      case DriveState::switch_on_disabled: sw = 0x0040; break;
      case DriveState::ready_to_switch_on: sw = 0x0031; break;
      case DriveState::switched_on: sw = 0x0033; break;
      case DriveState::operation_enabled: sw = 0x0037; break;
      case DriveState::quick_stop: sw = 0x0017; break;
      case DriveState::fault: sw = 0x0018; break;
    }
    sw |= 0x0200;  // remote
    const bool stopped = !st->moving;
    if (static_cast<int>(static_cast<std::int16_t>(r[kMode])) == kModeHoming) {
      if (stopped) sw |= 1u << 10;
      if (homing_ && stopped && st->homed) homing_ = false, homing_done_ = true;
      if (homing_done_) sw |= 1u << 12;
      if (homing_error_) sw |= 1u << 13;
    } else {
      if (stopped) sw |= 1u << 10;
      if (set_point_ack_) sw |= 1u << 12;
      if (state_ == DriveState::fault && error_ == kErrorFollowing) sw |= 1u << 13;
    }
    if (st->homed) sw |= 1u << 15;
    r[kStatus] = sw;
  }

  void written(std::uint16_t* r, int address, int count) override {
    std::lock_guard lock(mutex_);
    if (!(address <= kControl && address + count > kControl)) return;
    const std::uint16_t cw = r[kControl];
    const std::uint16_t rising = cw & ~control_;
    control_ = cw;
    transition(cw, rising);
    if (!(cw & 0x10)) set_point_ack_ = false;
    if (state_ != DriveState::operation_enabled) return;
    if (rising & 0x100) axis_->stop().ok();
    if (!(rising & 0x10) || (cw & 0x100)) return;
    if (static_cast<int>(static_cast<std::int16_t>(r[kMode])) == kModeHoming) {
      homing_done_ = homing_error_ = false;
      // 6099h (search for switch) and 609Ah, in counts/s and counts/s^2; 0 is no profile (the axis's own).
      set_profile_counts(get32(r, kVelocity), get32(r, kHomingAcceleration), get32(r, kHomingSpeed));
      homing_ = axis_->start_homing().ok();
      return;
    }
    if (static_cast<int>(static_cast<std::int16_t>(r[kMode])) != kModeProfilePosition) return;
    if (get32(r, kVelocity) == 0 || get32(r, kAcceleration) == 0 || get32(r, kDeceleration) == 0) return fail(kErrorParameter);
    // 6081h, 6083h, 6084h: the symmetric motion model speeds up and slows down at the lower rate.
    set_profile_counts(get32(r, kVelocity), std::min(get32(r, kAcceleration), get32(r, kDeceleration)));
    if (cw & 0x20) axis_->stop().ok();
    const hw::Status s = axis_->start_move(scale_.to_units(signed32(get32(r, kTarget))));
    if (!s) return fail(s.fault().kind == hw::FaultKind::invalid_argument ? kErrorLimit : kErrorParameter);
    set_point_ack_ = true;
  }

 private:
  void fail(std::uint32_t code) {
    error_ = code;
    state_ = DriveState::fault;
    axis_->stop().ok();
  }

  // The power state machine (IEC 61800-7-201 transitions 2-12, 15).
  void transition(std::uint16_t cw, std::uint16_t rising) {
    const DriveState before = state_;
    const bool shutdown = (cw & 0x87) == 0x06, switch_on = (cw & 0x8F) == 0x07, enable = (cw & 0x8F) == 0x0F;
    const bool disable_voltage = (cw & 0x82) == 0x00, quick_stop = (cw & 0x86) == 0x02;
    switch (state_) {
      case DriveState::fault:
        if (rising & 0x80) {
          axis_->reset_alarm().ok();
          error_ = 0;
          homing_error_ = false;
          state_ = DriveState::switch_on_disabled;
        }
        break;
      case DriveState::switch_on_disabled:
        if (shutdown) state_ = DriveState::ready_to_switch_on;
        break;
      case DriveState::ready_to_switch_on:
        if (switch_on) state_ = DriveState::switched_on;
        else if (enable) state_ = DriveState::operation_enabled;
        else if (disable_voltage) state_ = DriveState::switch_on_disabled;
        break;
      case DriveState::switched_on:
        if (enable) state_ = DriveState::operation_enabled;
        else if (shutdown) state_ = DriveState::ready_to_switch_on;
        else if (disable_voltage) state_ = DriveState::switch_on_disabled;
        break;
      case DriveState::operation_enabled:
        if (switch_on) state_ = DriveState::switched_on;
        else if (shutdown) state_ = DriveState::ready_to_switch_on;
        else if (disable_voltage) state_ = DriveState::switch_on_disabled;
        else if (quick_stop) state_ = DriveState::quick_stop;
        break;
      case DriveState::quick_stop:
        if (disable_voltage) state_ = DriveState::switch_on_disabled;
        else if (enable) state_ = DriveState::operation_enabled;
        break;
    }
    if (before == DriveState::operation_enabled && state_ != DriveState::operation_enabled) {
      axis_->stop().ok();
      homing_ = false;
    }
  }

  DriveState state_ = DriveState::switch_on_disabled;
  std::uint16_t control_ = 0;
  std::uint32_t error_ = 0;
  bool set_point_ack_ = false, homing_ = false, homing_done_ = false, homing_error_ = false;
};

}  // namespace

std::shared_ptr<DrivePeer> make_cia402_drive(std::shared_ptr<SimAxis> axis, hw::CountScale scale) {
  return std::make_shared<Cia402Drive>(std::move(axis), scale);
}

}  // namespace gantry::sim::peers
