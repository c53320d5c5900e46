// One machine axis of a GRBL controller as a gantry axis.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "grbl_controller.h"
#include "../text.h"

namespace gantry::drivers {
namespace {

class GrblAxis final : public hw::Axis {
 public:
  GrblAxis(const hw::AxisSpec& spec, const GrblAxisOptions& o, std::shared_ptr<GrblController> c, std::shared_ptr<hw::Clock> clock)
      : spec_(spec), o_(o), c_(std::move(c)), clock_(std::move(clock)), index_(grbl::axis_index(o.letter)) {
    o_.scale.home_position = spec_.home_position;
    if (index_ < 0) std::abort();  // validated when the config is read
  }

  const hw::AxisSpec& spec() const override { return spec_; }
  hw::Status connect() override { return c_->connect(spec_.name); }

  hw::Result<hw::DeviceInfo> info() override {
    auto v = c_->build_info(spec_.name);
    if (!v) return v.fault();
    return hw::DeviceInfo{"GRBL", v.value(), "", "", c_->describe() + ", axis " + std::string(1, o_.letter)};
  }

  hw::Status start_homing() override {
    const auto cmd = c_->homing_line(o_.letter, spec_.name);
    if (!cmd) return cmd.fault();
    if (auto s = c_->send(*cmd, o_.letter, true, spec_.name); !s) return s;
    homing_ = true;
    target_ = spec_.home_position;
    return {};
  }

  hw::Status start_move(double position) override {
    auto st = c_->status(spec_.name);
    if (!st) return st.status();
    // The lock after a reset (Alarm state without an ALARM:N) only asks for homing.
    if (st->state == grbl::State::alarm && c_->alarm()) return fault(hw::FaultKind::alarm, alarm_words() + "; reset it first");
    if (!c_->homed(o_.letter)) return fault(hw::FaultKind::not_ready, "not homed");
    if (homing_ || c_->pending(o_.letter)) return fault(hw::FaultKind::not_ready, "still moving");
    if (!std::isfinite(position) || position < spec_.min || position > spec_.max)
      return fault(hw::FaultKind::invalid_argument, "target " + fixed(position, 4) + " outside the soft limits [" + fixed(spec_.min, 4) +
                                                        ", " + fixed(spec_.max, 4) + "]");
    const double mpos = o_.scale.to_counts_exact(position);
    const double feed_per_min = spec_.max_velocity * o_.scale.counts_per_unit * 60;
    char line[120];
    std::snprintf(line, sizeof line, "G90 G53 G1 %c%.4f F%.1f", o_.letter, mpos, feed_per_min);
    if (auto s = c_->send(line, o_.letter, false, spec_.name); !s) return s;
    target_ = position;
    return {};
  }

  hw::Status wait_idle(double timeout_s) override {
    const hw::Deadline deadline(*clock_, timeout_s);
    while (true) {
      if (auto s = c_->pump(0, spec_.name); !s) return s;
      if (auto e = c_->take_error(o_.letter)) {
        homing_ = false;
        const auto code = grbl::parse_code(e->substr(0, e->find(' ')), "error:");
        return fault(c_->alarm() ? hw::FaultKind::alarm : code ? grbl::error_kind(*code) : hw::FaultKind::failed, *e);
      }
      // A report asked for while our line was still unanswered may predate it (GRBL answers '?' at
      // once and parses lines in order): judge only reports taken after the "ok".
      const bool was_pending = c_->pending(o_.letter);
      auto st = c_->status(spec_.name);
      if (!st) return st.status();
      if (was_pending && !c_->pending(o_.letter)) continue;
      if (st->state == grbl::State::alarm && !c_->pending(o_.letter)) {
        homing_ = false;
        return fault(hw::FaultKind::alarm, alarm_words());
      }
      const double at = position_of(*st);
      const bool busy = c_->pending(o_.letter) || st->state == grbl::State::run || st->state == grbl::State::home ||
                        st->state == grbl::State::jog || (st->state == grbl::State::hold && st->substate != 0);
      if (!busy && homing_) {
        homing_ = false;
        target_ = at;
        return {};
      }
      if (!busy) {
        const double off = std::abs(at - target_);
        if (off <= spec_.tolerance) return {};
        return fault(hw::FaultKind::alarm, "stopped at " + fixed(at, 4) + ", " + fixed(off, 4) + " from the target " + fixed(target_, 4) +
                                               " (state " + grbl::state_name(st->state) + ")");
      }
      if (deadline.expired())
        return fault(hw::FaultKind::timeout, std::string(homing_ ? "homing" : "move") + " not done after " + fixed(timeout_s, 4) +
                                                 " s (at " + fixed(at, 4) + ", target " + fixed(target_, 4) + ")");
      clock_->pause_real_s(c_->options().poll_interval_s);
    }
  }

  hw::Result<hw::AxisState> state() override {
    if (auto s = c_->pump(0, spec_.name); !s) return s.fault();
    auto st = c_->status(spec_.name);
    if (!st) return st.fault();
    hw::AxisState a;
    a.position = position_of(*st);
    a.target = target_;
    a.connected = true;
    a.homed = c_->homed(o_.letter) && !homing_;
    a.moving = c_->pending(o_.letter) || st->state == grbl::State::run || st->state == grbl::State::home ||
               st->state == grbl::State::jog;
    a.alarm = st->state == grbl::State::alarm && c_->alarm();
    if (a.alarm) a.alarm_text = alarm_words();
    return a;
  }

  hw::Status stop() override {
    if (auto s = c_->feed_hold_and_reset(spec_.name); !s) return s;
    homing_ = false;
    auto st = c_->status(spec_.name);
    if (st) target_ = position_of(*st);
    return {};
  }

  // Only an alarm or the lock needs the soft reset and $X (which lose the home): after a plain stop
  // (a completed feed hold and reset) the controller keeps its position and home.
  hw::Status reset_alarm() override {
    homing_ = false;
    auto st = c_->status(spec_.name);
    if (!st) return st.status();
    if (st->state != grbl::State::alarm && !c_->alarm() && !c_->locked()) return {};
    return c_->unlock(spec_.name);
  }

  // $110+i max rate [mm/min], $120+i acceleration [mm/s^2], $130+i max travel [mm] (machine units),
  // $22 homing cycle enable (GRBL 1.1 settings, doc/markdown/settings.md).
  hw::Result<std::vector<hw::DeviceLimit>> device_limits() override {
    auto s = c_->settings(spec_.name);
    if (!s) return s.fault();
    using Q = hw::DeviceLimit::Quantity;
    const double c = o_.scale.counts_per_unit;
    std::vector<hw::DeviceLimit> out;
    auto add = [&](Q q, int n, double per_unit, const char* unit) {
      const auto it = s->find(n);
      if (it == s->end()) return;
      std::string setting(1, '$');  // appended, not "$" + ...: GCC 12's -Wrestrict false positive
      setting.append(std::to_string(n));
      out.push_back({q, it->second / per_unit, setting, per_unit, unit, "", ""});
    };
    add(Q::max_velocity, 110 + index_, 60 * c, "mm/min");
    add(Q::acceleration, 120 + index_, c, "mm/s^2");
    add(Q::travel, 130 + index_, c, "mm");
    add(Q::homing_enabled, 22, 1, "");
    if (auto h = homing_limits(*s)) out.insert(out.end(), h->begin(), h->end());
    return out;
  }

 private:
  // Where the homing cycle leaves this axis and which way it searches. $23 bit `index_` set: toward
  // negative machine positions. A stock 1.1h build then sets the machine position to -$130+$27
  // (toward negative) or -$27 (toward positive); a build with HOMING_FORCE_SET_ORIGIN ([OPT:] 'Z')
  // sets 0 (limits.c, limits_go_home; settings.md $23, $27, $130).
  std::optional<std::vector<hw::DeviceLimit>> homing_limits(const std::map<int, double>& s) {
    const auto dir = s.find(23), pulloff = s.find(27), travel = s.find(130 + index_);
    if (dir == s.end() || pulloff == s.end() || travel == s.end()) return std::nullopt;
    if (!(dir->second >= 0 && dir->second <= 255)) return std::nullopt;  // $23 is a mask of bits: not one to read
    using Q = hw::DeviceLimit::Quantity;
    const bool negative = (static_cast<long>(dir->second) >> index_) & 1;
    const bool origin = c_->build_options().find('Z') != std::string::npos;
    const double machine = origin ? 0 : negative ? -travel->second + pulloff->second : -pulloff->second;
    const std::string bit = "bit " + std::to_string(index_) + " (" + std::string(1, o_.letter) + ") of $23";
    char m[64];
    std::snprintf(m, sizeof m, "%g", machine);
    hw::DeviceLimit home{Q::home_position, o_.scale.to_units(machine), origin ? "$23" : negative ? "$130, $27" : "$27", 1, "mm", "", ""};
    home.device_value = std::string("machine position ") + m + " mm" + (origin ? " (HOMING_FORCE_SET_ORIGIN)" : negative ? " (-$130+$27)" : " (-$27)");
    home.remedy = std::string("backend/home_machine_position = ") + m;
    hw::DeviceLimit way{Q::home_direction, (negative ? -1.0 : 1.0) * o_.scale.sign, "$23", 1, "", "", ""};
    way.device_value = bit + (negative ? " set: toward negative machine positions" : " clear: toward positive machine positions");
    way.remedy = std::string(negative ? "clear " : "set ") + bit;
    return std::vector<hw::DeviceLimit>{home, way};
  }

  hw::Fault fault(hw::FaultKind k, std::string m) const { return {k, spec_.name, std::move(m)}; }
  double position_of(const grbl::StatusReport& st) const { return o_.scale.to_units(st.mpos[index_]); }
  std::string alarm_words() {
    if (const auto a = c_->alarm()) return "ALARM:" + std::to_string(*a) + " " + grbl::alarm_text(*a);
    return "locked after a reset: homing required ($H) or unlock ($X)";
  }

  hw::AxisSpec spec_;
  GrblAxisOptions o_;
  std::shared_ptr<GrblController> c_;
  std::shared_ptr<hw::Clock> clock_;
  int index_;
  bool homing_ = false;
  double target_ = 0;
};

}  // namespace

std::unique_ptr<hw::Axis> make_grbl_axis(const hw::AxisSpec& spec, const GrblAxisOptions& options,
                                         std::shared_ptr<GrblController> controller, std::shared_ptr<hw::Clock> clock) {
  return std::make_unique<GrblAxis>(spec, options, std::move(controller), std::move(clock));
}

}  // namespace gantry::drivers
