#include "sim/sim_axis.h"

#include <bit>
#include <cmath>
#include <cstdio>

#include "base/checksum.h"
#include "gantry/motion.h"
#include "sim_util.h"

namespace gantry::sim {
namespace {

constexpr double kStallFraction = 0.4;    // where a stalled move stops
constexpr double kHomingSpeedFraction = 0.5;
constexpr double kTimeEpsilon_s = 1e-9;  // the virtual clock adds durations in floating point

}  // namespace

SimAxis::SimAxis(std::shared_ptr<SimWorld> world, const AxisConfig& config)
    : world_(std::move(world)), config_(config), name_hash_(brdf::checksum64(config.name.data(), config.name.size())) {
  const ConfigNode b(config.backend.params, world_->config().file, config.backend.pointer);
  b.only_keys({"type", "positioning_error_sd", "encoder_resolution", "hard_limit_margin", "initial_position"});
  // Physical bounds in the axis's unit (deg or mm): an encoder coarser than twice the tolerance
  // could never report an arrival, an error beyond 10 units or a margin beyond 1000 is no gantry.
  error_sd_ = b.range("positioning_error_sd", 0, 0, 10);
  resolution_ = b.at_most("encoder_resolution", b.range("encoder_resolution", 0, 0, 1), 2 * config.tolerance);
  hard_margin_ = b.range("hard_limit_margin", 2, 1e-3, 1000);
  const double initial = b.number("initial_position", config.home_position);
  if (initial < config.min - hard_margin_ || initial > config.max + hard_margin_)
    b.fail("initial_position", "must lie within the hard limits");
  from_ = to_ = target_ = initial;
  world_->attach(this);
}

SimAxis::~SimAxis() { world_->detach(this); }

double SimAxis::end_time() const { return t0_ + duration_; }

double SimAxis::position_at(double t) const {
  if (duration_ <= 0) return to_;
  double tt = t - t0_;
  if (pending_ == Fault::stall) tt = std::min(tt, kStallFraction * duration_);
  if (pending_ == Fault::timeout) tt = std::min(tt, 0.5 * duration_);
  const double d = std::abs(to_ - from_);
  if (d == 0) return to_;
  const double s = trapezoid_position(d, velocity_, acceleration_, tt) / d;
  return from_ + (to_ - from_) * s;
}

void SimAxis::set_profile(double velocity, double acceleration, double homing_velocity) {
  std::lock_guard lock(mutex_);
  profile_velocity_ = velocity;
  profile_acceleration_ = acceleration;
  profile_homing_velocity_ = homing_velocity;
}

double SimAxis::true_position() const {
  std::lock_guard lock(mutex_);
  return position_at(world_->clock().now_s());
}

hw::Status SimAxis::check_link() const {
  if (!connected_) return fault(hw::FaultKind::disconnected, "not connected");
  return {};
}

// Latches the outcome of a finished move: stall alarm, hard limits, homing complete.
void SimAxis::settle_if_done() {
  const double now = world_->clock().now_s();
  if (duration_ <= 0) return;
  if (pending_ == Fault::stall && now >= t0_ + kStallFraction * duration_ - kTimeEpsilon_s) {
    const double p = position_at(now);
    from_ = to_ = p;
    duration_ = 0;
    pending_ = Fault::none;
    alarm_ = true;
    homed_ = false;
    homing_ = false;
    alarm_text_ = fmt("following error: stalled at %.3f, %.3f from target", p, std::abs(target_ - p));
    return;
  }
  if (pending_ == Fault::none && now >= end_time() - kTimeEpsilon_s) {
    duration_ = 0;
    if (homing_) {
      homing_ = false;
      homed_ = true;
    }
    if (to_ < config_.min - hard_margin_ || to_ > config_.max + hard_margin_) {
      alarm_ = true;
      alarm_text_ = fmt("hard limit switch at %.3f", to_);
    }
  }
}

void SimAxis::begin(double target, double error) {
  const double now = world_->clock().now_s();
  const double p = position_at(now);
  from_ = p;
  target_ = target;
  to_ = target + error;
  t0_ = now;
  const double v = profile_velocity_ > 0 ? profile_velocity_ : config_.max_velocity;
  velocity_ = !homing_ ? v : profile_homing_velocity_ > 0 ? profile_homing_velocity_ : v * kHomingSpeedFraction;
  acceleration_ = profile_acceleration_ > 0 ? profile_acceleration_ : config_.acceleration;
  duration_ = trapezoid_time_s(to_ - from_, velocity_, acceleration_);
  if (duration_ == 0) duration_ = 1e-9;
}

hw::Result<hw::DeviceInfo> SimAxis::info() {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s.fault();
  return hw::DeviceInfo{"simulation", "simulated axis", config_.name, "", "in-process"};
}

hw::Status SimAxis::connect() {
  std::lock_guard lock(mutex_);
  if (hw::steady_now_s() < outage_until_real_s_) return fault(hw::FaultKind::disconnected, "no answer (simulated outage)");
  connected_ = true;
  return {};
}

hw::Status SimAxis::start_homing() {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s;
  settle_if_done();
  if (alarm_) return fault(hw::FaultKind::alarm, "in alarm (" + alarm_text_ + "); reset it first");
  homing_ = true;
  homed_ = false;
  pending_ = Fault::none;
  begin(config_.home_position, 0.0);  // the end switch defines the home position exactly
  return {};
}

hw::Status SimAxis::start_move(double position) {
  std::lock_guard lock(mutex_);
  const auto spec = world_->faults().next_fault(config_.name);
  const InjectedFault injected = spec ? spec->kind : InjectedFault::none;
  if (injected == InjectedFault::disconnect) connected_ = false;
  if (injected == InjectedFault::outage) {
    connected_ = false;
    outage_until_real_s_ = hw::steady_now_s() + spec->duration_s;
  }
  if (auto s = check_link(); !s) return s;
  settle_if_done();
  if (alarm_) return fault(hw::FaultKind::alarm, "in alarm (" + alarm_text_ + "); reset it first");
  if (!homed_) return fault(hw::FaultKind::not_ready, "not homed");
  if (duration_ > 0) return fault(hw::FaultKind::not_ready, "still moving");
  if (!std::isfinite(position) || position < config_.min || position > config_.max)
    return fault(hw::FaultKind::invalid_argument,
                 fmt("target %.4f outside the soft limits [%g, %g]", position, config_.min, config_.max));
  if (injected == InjectedFault::alarm) {
    alarm_ = true;
    alarm_text_ = "drive fault (injected)";
    return fault(hw::FaultKind::alarm, "drive fault (injected)");
  }
  pending_ = injected == InjectedFault::stall ? Fault::stall : injected == InjectedFault::timeout ? Fault::timeout : Fault::none;
  // Repeatable, as a lead screw's pitch error: the same target is reached with the same error at
  // every visit, whatever came before (a resumed scan reaches its poses as the uninterrupted one did).
  const std::uint64_t key[3] = {world_->settings().seed, name_hash_, std::bit_cast<std::uint64_t>(position)};
  double err = error_sd_ > 0 ? error_sd_ * Gaussian(brdf::checksum64(key, sizeof key))() : 0.0;
  begin(position, err);
  return {};
}

hw::Status SimAxis::wait_idle(double timeout_s) {
  double wait = 0;
  {
    std::lock_guard lock(mutex_);
    if (auto s = check_link(); !s) return s;
    settle_if_done();
    if (alarm_) return fault(hw::FaultKind::alarm, alarm_text_);
    if (duration_ <= 0) return {};
    const double now = world_->clock().now_s();
    double done = end_time();
    if (pending_ == Fault::stall) done = t0_ + kStallFraction * duration_;
    if (pending_ == Fault::timeout) done = 1e300;
    wait = std::min(done - now, timeout_s);
  }
  world_->clock().wait_s(std::max(0.0, wait));
  std::lock_guard lock(mutex_);
  settle_if_done();
  if (alarm_) return fault(hw::FaultKind::alarm, alarm_text_);
  if (duration_ > 0) return fault(hw::FaultKind::timeout, fmt("not in position after %.2f s", timeout_s));
  return {};
}

hw::Result<hw::AxisState> SimAxis::state() {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s.fault();
  settle_if_done();
  hw::AxisState st;
  const double p = position_at(world_->clock().now_s());
  st.position = resolution_ > 0 ? std::round(p / resolution_) * resolution_ : p;
  st.target = target_;
  st.connected = connected_;
  st.homed = homed_;
  st.moving = duration_ > 0;
  st.alarm = alarm_;
  st.alarm_text = alarm_text_;
  return st;
}

hw::Status SimAxis::stop() {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s;
  const double p = position_at(world_->clock().now_s());
  from_ = to_ = target_ = p;
  duration_ = 0;
  if (homing_) homing_ = false;
  pending_ = Fault::none;
  return {};
}

hw::Status SimAxis::reset_alarm() {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s;
  settle_if_done();
  alarm_ = false;
  alarm_text_.clear();
  return {};
}

}  // namespace gantry::sim
