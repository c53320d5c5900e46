#include "sim/sim_light.h"

#include <cmath>

namespace gantry::sim {

SimLight::SimLight(std::shared_ptr<SimWorld> world, const LightConfig& config) : world_(std::move(world)) {
  const ConfigNode b(config.backend.params, world_->config().file, config.backend.pointer);
  b.only_keys({"type", "warmup_drift", "warmup_time_constant_s"});
  drift_ = b.at_most("warmup_drift", b.at_least("warmup_drift", b.number("warmup_drift", 0), 0), 0.9);
  tau_s_ = b.range("warmup_time_constant_s", 60, 1e-3, 86400);
  world_->set_light_output([this] { return output(); });
}

SimLight::~SimLight() { world_->set_light_output(nullptr); }

hw::Status SimLight::check_link() const {
  if (!connected_) return hw::Fault{hw::FaultKind::disconnected, "light", "not connected"};
  return {};
}

hw::Status SimLight::connect() {
  std::lock_guard lock(mutex_);
  connected_ = true;
  return {};
}

hw::Result<hw::DeviceInfo> SimLight::info() {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s.fault();
  return hw::DeviceInfo{"simulation", "simulated lamp", "light", "", "in-process"};
}

hw::Status SimLight::set_on(bool on) {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s;
  if (on && !lamp_ok_) return hw::Fault{hw::FaultKind::alarm, "light", "lamp failed"};
  if (on && !on_) on_since_s_ = world_->clock().now_s();
  on_ = on;
  return {};
}

hw::Status SimLight::set_intensity(double f) {
  std::lock_guard lock(mutex_);
  if (auto s = check_link(); !s) return s;
  if (!(f > 0 && f <= 1))
    return hw::Fault{hw::FaultKind::invalid_argument, "light", "intensity " + std::to_string(f) + " outside (0, 1]"};
  intensity_ = f;
  return {};
}

hw::Result<hw::LightState> SimLight::state() {
  const InjectedFault injected = world_->faults().next("light");
  std::lock_guard lock(mutex_);
  if (injected == InjectedFault::disconnect) connected_ = false;
  flash_ = injected == InjectedFault::flash;
  if (injected == InjectedFault::failure) {
    lamp_ok_ = false;
    on_ = false;
  }
  if (auto s = check_link(); !s) return s.fault();
  hw::LightState st;
  st.on = on_;
  st.intensity = intensity_;
  st.on_time_s = on_ ? world_->clock().now_s() - on_since_s_ : 0;
  st.lamp_ok = lamp_ok_;
  if (!lamp_ok_) st.fault_text = "lamp failed";
  return st;
}

double SimLight::output() const {
  std::lock_guard lock(mutex_);
  if (!on_ || !lamp_ok_) return 0;
  const double flash = flash_ ? kFlashFactor : 1.0;
  return flash * intensity_ * (1 - drift_ * std::exp(-(world_->clock().now_s() - on_since_s_) / tau_s_));
}

}  // namespace gantry::sim
