#include "drivers/modbus_axis.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "drive_protocol.h"
#include "../text.h"

namespace gantry::drivers {
namespace {

class ModbusAxis final : public hw::Axis {
 public:
  ModbusAxis(const hw::AxisSpec& spec, const ModbusAxisOptions& o, std::shared_ptr<ModbusLink> link,
             std::shared_ptr<const RegisterMap> map, std::shared_ptr<hw::Clock> clock)
      : spec_(spec), o_(o), link_(std::move(link)), map_(std::move(map)), clock_(std::move(clock)) {
    o_.scale.home_position = spec_.home_position;
    if (!(o_.following_error_limit > 0)) o_.following_error_limit = 10 * spec_.tolerance;
    protocol_ = map_->protocol == ProtocolKind::cia402 ? make_cia402_protocol(*link_, *map_)
                                                        : make_direct_data_protocol(*link_, *map_);
  }

  const hw::AxisSpec& spec() const override { return spec_; }

  hw::Status connect() override {
    std::lock_guard lock(mutex_);
    if (auto s = link_->connect(); !s) return s;
    if (auto s = protocol_->enable(); !s) return s;
    auto st = protocol_->status();
    if (!st) return st.status();
    if (!st->homed) homed_ = false;  // unknown after a reconnect: home again
    target_ = o_.scale.to_units(st->position_counts);
    return {};
  }

  hw::Result<hw::DeviceInfo> info() override {
    std::lock_guard lock(mutex_);
    auto v = read_values(*link_, map_->word_order, {map_->vendor_id, map_->product_code, map_->revision, map_->serial_number});
    if (!v) return v.fault();
    hw::DeviceInfo d;
    d.model = map_->name;
    auto hex = [](std::uint32_t x) {
      char b[16];
      std::snprintf(b, sizeof b, "0x%08X", x);
      return std::string(b);
    };
    if (map_->vendor_id.present()) d.vendor = "vendor id " + hex((*v)[0]);
    if (map_->product_code.present()) d.model += ", product " + hex((*v)[1]);
    if (map_->revision.present()) d.firmware = "revision " + hex((*v)[2]);
    if (map_->serial_number.present()) d.serial = std::to_string((*v)[3]);
    d.link = link_->describe();
    return d;
  }

  hw::Status start_homing() override {
    std::lock_guard lock(mutex_);
    auto st = protocol_->status();
    if (!st) return st.status();
    if (st->alarm) return fault(hw::FaultKind::alarm, "in alarm (" + map_->alarm_text(st->alarm_code) + "); reset it first");
    const double cpu = o_.scale.counts_per_unit;
    if (auto s = protocol_->home(spec_.home_direction * o_.scale.sign, spec_.max_velocity * o_.homing_speed_fraction * cpu,
                                 spec_.acceleration * cpu);
        !s)
      return s;
    homing_ = true;
    stopping_ = false;
    homed_ = false;
    target_ = spec_.home_position;
    started_real_s_ = hw::steady_now_s();
    return {};
  }

  hw::Status start_move(double position) override {
    std::lock_guard lock(mutex_);
    auto st = protocol_->status();
    if (!st) return st.status();
    if (st->alarm) return fault(hw::FaultKind::alarm, "in alarm (" + map_->alarm_text(st->alarm_code) + "); reset it first");
    if (!is_homed(*st)) return fault(hw::FaultKind::not_ready, "not homed");
    if (st->moving || homing_) return fault(hw::FaultKind::not_ready, "still moving");
    if (!std::isfinite(position) || position < spec_.min || position > spec_.max)
      return fault(hw::FaultKind::invalid_argument, "target " + fixed(position, 4) + " outside the soft limits [" +
                                                        fixed(spec_.min, 4) + ", " + fixed(spec_.max, 4) + "]");
    const auto counts = o_.scale.to_counts(position);
    if (!counts) return fault(hw::FaultKind::invalid_argument, "target " + fixed(position, 4) + " beyond the drive's 32-bit range");
    const double cpu = o_.scale.counts_per_unit;
    if (auto s = protocol_->move(*counts, spec_.max_velocity * cpu, spec_.acceleration * cpu); !s) return s;
    target_ = position;
    stopping_ = false;
    started_real_s_ = hw::steady_now_s();
    return {};
  }

  hw::Status wait_idle(double timeout_s) override {
    const hw::Deadline deadline(*clock_, timeout_s);
    while (true) {
      {
        std::lock_guard lock(mutex_);
        auto st = protocol_->status();
        if (!st) return st.status();
        const bool over = deadline.expired();
        if (auto done = settled(*st, over)) return *done;
        if (over) {
          const double at = o_.scale.to_units(st->position_counts);
          return fault(hw::FaultKind::timeout, std::string(homing_ ? "homing" : "move") + " not done after " + fixed(timeout_s, 4) +
                                                   " s (at " + fixed(at, 4) + ", target " + fixed(target_, 4) + ")" +
                                                   (homing_ ? protocol_->homing_note() : ""));
        }
      }
      clock_->pause_real_s(o_.poll_interval_s);
    }
  }

  hw::Result<hw::AxisState> state() override {
    std::lock_guard lock(mutex_);
    auto st = protocol_->status();
    if (!st) return st.fault();
    hw::AxisState a;
    a.position = o_.scale.to_units(st->position_counts);
    a.target = target_;
    a.connected = true;
    a.homed = is_homed(*st);
    a.moving = st->moving || (homing_ && !st->homed.value_or(false));
    a.alarm = st->alarm;
    if (st->alarm) a.alarm_text = map_->alarm_text(st->alarm_code);
    return a;
  }

  hw::Status stop() override {
    std::lock_guard lock(mutex_);
    if (auto s = protocol_->stop(); !s) return s;
    homing_ = false;
    stopping_ = true;  // a drive decelerates: where it comes to rest is the new target
    auto st = protocol_->status();
    if (st) target_ = o_.scale.to_units(st->position_counts);
    return {};
  }

  hw::Status reset_alarm() override {
    std::lock_guard lock(mutex_);
    if (auto s = protocol_->reset_alarm(); !s) return s;
    homing_ = false;
    return {};
  }

 private:
  hw::Fault fault(hw::FaultKind k, std::string m) const { return {k, spec_.name, std::move(m)}; }
  double link_timeout_s() const {
    const auto& lo = link_->options();
    return (lo.retries + 1) * lo.response_timeout_s;
  }
  bool is_homed(const DriveStatus& st) const { return st.homed ? *st.homed && !homing_ : homed_; }

  // The outcome of a wait once the drive status says the motion has ended; nullopt while it goes on.
  // `wait_over`: the wait's deadline has passed, so a drive standing still off target is a following
  // error even within its start time (real), which a fast gantry time scale can outlast.
  std::optional<hw::Status> settled(const DriveStatus& st, bool wait_over) {
    const double at = o_.scale.to_units(st.position_counts);
    const double since = hw::steady_now_s() - started_real_s_;
    if (st.alarm) {
      homing_ = false;
      return hw::Status(fault(hw::FaultKind::alarm, map_->alarm_text(st.alarm_code)));
    }
    if (homing_) {
      if (st.homing_error) {
        homing_ = false;
        return hw::Status(fault(hw::FaultKind::alarm, "homing failed (at " + fixed(at, 4) + ")"));
      }
      const bool done = st.homed ? *st.homed && !st.moving : !st.moving && since > o_.start_timeout_s;
      if (!done) return std::nullopt;
      homing_ = false;
      homed_ = true;
      target_ = at;
      return hw::Status{};
    }
    if (st.following_error_counts && std::abs(*st.following_error_counts) * o_.scale.units_per_count() > o_.following_error_limit) {
      protocol_->stop().ok();
      return hw::Status(fault(hw::FaultKind::alarm, "following error " + fixed(std::abs(*st.following_error_counts) * o_.scale.units_per_count(), 4) +
                                                        " > " + fixed(o_.following_error_limit, 4) + " (stopped)"));
    }
    if (st.moving) return std::nullopt;
    if (stopping_) {
      stopping_ = false;
      target_ = at;
      return hw::Status{};
    }
    const double off = std::abs(at - target_);
    if (off <= spec_.tolerance) return hw::Status{};
    if (since < o_.start_timeout_s && !wait_over) return std::nullopt;  // the drive has not begun yet
    return hw::Status(fault(hw::FaultKind::alarm, "following error: stopped at " + fixed(at, 4) + ", " + fixed(off, 4) +
                                                      " from the target " + fixed(target_, 4) + " (tolerance " + fixed(spec_.tolerance, 4) + ")"));
  }

  hw::AxisSpec spec_;
  ModbusAxisOptions o_;
  std::shared_ptr<ModbusLink> link_;
  std::shared_ptr<const RegisterMap> map_;
  std::shared_ptr<hw::Clock> clock_;
  std::unique_ptr<DriveProtocol> protocol_;
  std::mutex mutex_;
  bool homed_ = false, homing_ = false, stopping_ = false;
  double target_ = 0, started_real_s_ = -1e9;
};

}  // namespace

std::unique_ptr<hw::Axis> make_modbus_axis(const hw::AxisSpec& spec, const ModbusAxisOptions& options,
                                           std::shared_ptr<ModbusLink> link, std::shared_ptr<const RegisterMap> map,
                                           std::shared_ptr<hw::Clock> clock) {
  return std::make_unique<ModbusAxis>(spec, options, std::move(link), std::move(map), std::move(clock));
}

}  // namespace gantry::drivers
