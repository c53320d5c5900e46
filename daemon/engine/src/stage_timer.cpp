#include "gantryd/engine/stage_timer.h"

#include <spdlog/spdlog.h>

namespace gantry::daemon {

StageTimer::Scope::Scope(StageTimer* timer, std::string stage)
    : timer_(timer), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {
  if (timer_) timer_->begin(stage_);
}

StageTimer::Scope::~Scope() {
  if (timer_) timer_->add(stage_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
}

void StageTimer::add(const std::string& stage, double seconds) {
  spdlog::info("{}{}{}: {:.3f} s", label_, label_.empty() ? "" : ": ", stage, seconds);
  for (auto& [name, s] : stages_)
    if (name == stage) {
      s += seconds;
      return;
    }
  stages_.emplace_back(stage, seconds);
}

nlohmann::json StageTimer::json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, s] : stages_) j[name] = s;
  return j;
}

}  // namespace gantry::daemon
