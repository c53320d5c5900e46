#include "gantry/hw/clock.h"

#include <chrono>
#include <thread>

namespace gantry::hw {

double steady_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Clock::pause_real_s(double real_s) {
  if (real_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(real_s));
}

void SteadyClock::wait_s(double d) {
  if (d > 0) std::this_thread::sleep_for(std::chrono::duration<double>(d));
}

Deadline::Deadline(const Clock& clock, double timeout_s, double min_real_s)
    : clock_(&clock), timeout_s_(timeout_s), end_s_(clock.now_s() + timeout_s), end_real_s_(steady_now_s() + min_real_s) {}

bool Deadline::expired() const { return clock_->now_s() >= end_s_ && steady_now_s() >= end_real_s_; }

}  // namespace gantry::hw
