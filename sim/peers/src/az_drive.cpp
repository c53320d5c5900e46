// An Oriental Motor AZ-style drive in direct data operation (addresses, bits and units from the AZ
// series' Modbus manual; 32-bit values, upper word at the lower address): speed in Hz (steps/s),
// starting/changing rate and stopping deceleration in 0.001 kHz/s (= 1 steps/s^2), operating current
// in 0.1 %. Out-of-range data is alarm 0x70, operation data error. The simulated move speeds up and
// slows down at the lower of the two rates (the motion model's trapezoid is symmetric).
#include <algorithm>
#include <cmath>

#include "register_words.h"
#include "sim/peers/drive_peers.h"

namespace gantry::sim::peers {
namespace {

// The direct data block from 0x0058, 8 x 32-bit: No., method, position, speed, rate, stop rate, current, trigger.
constexpr int kMethod = 0x005A, kPosition = 0x005C, kSpeed = 0x005E, kRate = 0x0060, kStopRate = 0x0062, kCurrent = 0x0064,
              kTrigger = 0x0066;
constexpr std::int64_t kMaxSpeedHz = 4000000, kMaxRate = 1000000000, kMaxCurrent = 1000;
constexpr int kInput = 0x007C, kOutput = 0x007E, kAlarm = 0x0080, kCommandPosition = 0x00C6, kFeedback = 0x00CC;
constexpr int kAzRegisters = 0x0100;
constexpr int kInZhome = 4, kInStop = 5, kInAlarmReset = 7;
constexpr int kOutHomeEnd = 4, kOutReady = 5, kOutAlarm = 7, kOutMove = 13, kOutInPos = 14;
constexpr std::uint32_t kAlarmDeviation = 0x10, kAlarmHardOvertravel = 0x66, kAlarmSoftOvertravel = 0x67,
                        kAlarmOperationData = 0x70;

class AzDrive final : public DrivePeer {
 public:
  AzDrive(std::shared_ptr<SimAxis> axis, hw::CountScale scale) : DrivePeer(std::move(axis), scale) {}

  int register_count() const override { return kAzRegisters; }

  void raise_alarm(std::uint32_t code) override {
    std::lock_guard lock(mutex_);
    axis_->stop().ok();
    alarm_ = code;
  }

  void refresh(std::uint16_t* r) override {
    std::lock_guard lock(mutex_);
    auto st = axis_->state();
    if (!st) return;
    if (st->alarm && alarm_ == 0)
      alarm_ = st->alarm_text.find("limit") != std::string::npos ? kAlarmHardOvertravel : kAlarmDeviation;
    const auto pos = scale_.to_counts(st->position).value_or(0);
    const auto target = scale_.to_counts(st->target).value_or(0);
    put32(r, kFeedback, static_cast<std::uint32_t>(pos));
    put32(r, kCommandPosition, static_cast<std::uint32_t>(target));
    put32(r, kAlarm, alarm_);
    const bool alarm = alarm_ != 0;
    const bool in_pos = !st->moving && !alarm && std::abs(st->position - st->target) <= axis_->spec().tolerance;
    std::uint32_t out = 0;
    if (st->homed) out |= 1u << kOutHomeEnd;
    if (!alarm && !st->moving) out |= 1u << kOutReady;
    if (alarm) out |= 1u << kOutAlarm;
    if (st->moving) out |= 1u << kOutMove;
    if (in_pos) out |= 1u << kOutInPos;
    put32(r, kOutput, out);
  }

  void written(std::uint16_t* r, int address, int count) override {
    std::lock_guard lock(mutex_);
    const int end = address + count;
    if (address <= kInput + 1 && end > kInput) {
      const std::uint32_t in = get32(r, kInput);
      const std::uint32_t rising = in & ~input_;
      input_ = in;
      if (rising & (1u << kInAlarmReset)) {
        axis_->reset_alarm().ok();
        alarm_ = 0;
      }
      if (rising & (1u << kInStop)) axis_->stop().ok();
      if ((rising & (1u << kInZhome)) && alarm_ == 0) axis_->start_homing().ok();
    }
    if (address <= kTrigger + 1 && end > kTrigger && get32(r, kTrigger) != 0) {
      put32(r, kTrigger, 0);
      start(r);
    }
  }

 private:
  void start(const std::uint16_t* r) {
    if (alarm_ != 0) return;
    const std::int64_t speed = std::abs(static_cast<std::int64_t>(signed32(get32(r, kSpeed))));
    const std::int64_t rate = get32(r, kRate), stop_rate = get32(r, kStopRate), current = get32(r, kCurrent);
    if (get32(r, kMethod) != 1 || speed == 0 || speed > kMaxSpeedHz || rate < 1 || rate > kMaxRate || stop_rate < 1 ||
        stop_rate > kMaxRate || current > kMaxCurrent) {
      alarm_ = kAlarmOperationData;
      return;
    }
    set_profile_counts(static_cast<double>(speed), static_cast<double>(std::min(rate, stop_rate)));
    const double target = scale_.to_units(signed32(get32(r, kPosition)));
    const hw::Status s = axis_->start_move(target);
    if (!s) alarm_ = s.fault().kind == hw::FaultKind::invalid_argument ? kAlarmSoftOvertravel : kAlarmOperationData;
  }

  std::uint32_t alarm_ = 0, input_ = 0;
};

}  // namespace

std::shared_ptr<DrivePeer> make_az_drive(std::shared_ptr<SimAxis> axis, hw::CountScale scale) {
  return std::make_shared<AzDrive>(std::move(axis), scale);
}

}  // namespace gantry::sim::peers
