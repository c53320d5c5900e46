#include "gantryd/engine/job_control.h"

namespace gantry::daemon {

const char* stop_kind_name(StopKind k) {
  switch (k) {
    case StopKind::none: return "none";
    case StopKind::abort: return "aborted";
    case StopKind::estop: return "emergency stop";
    case StopKind::shutdown: return "shutdown";
  }
  return "?";
}

void JobControl::pause() {
  std::lock_guard lock(m_);
  paused_ = true;
}

void JobControl::resume() {
  {
    std::lock_guard lock(m_);
    paused_ = false;
  }
  cv_.notify_all();
}

void JobControl::stop(StopKind kind) {
  {
    std::lock_guard lock(m_);
    if (stop_ == StopKind::none) stop_ = kind;
  }
  cv_.notify_all();
}

bool JobControl::stop_requested() const {
  std::lock_guard lock(m_);
  return stop_ != StopKind::none;
}

StopKind JobControl::stop_kind() const {
  std::lock_guard lock(m_);
  return stop_;
}

bool JobControl::paused() const {
  std::lock_guard lock(m_);
  return paused_;
}

}  // namespace gantry::daemon
