#pragma once
// Requests from other threads to a running job (thread-safe). The job asks at each sample boundary
// (checkpoint) and during moves (stop_requested); pause takes effect after the current sample.
#include <condition_variable>
#include <mutex>
#include <string>

namespace gantry::daemon {

enum class StopKind { none, abort, estop, shutdown };
const char* stop_kind_name(StopKind k);  // "none", "aborted", "emergency stop", "shutdown"

class JobControl {
 public:
  void pause();
  void resume();
  // Ends the job at the next check; the first request wins (an e-stop after an abort stays an abort).
  void stop(StopKind kind);
  bool stop_requested() const;
  StopKind stop_kind() const;
  bool paused() const;
  // Blocks while paused; true to go on, false once a stop is requested. `on_pause(true)` is called
  // when the job starts waiting, `on_pause(false)` when it goes on.
  template <class F>
  bool checkpoint(F&& on_pause) {
    std::unique_lock lock(m_);
    if (paused_ && stop_ == StopKind::none) {
      lock.unlock();
      on_pause(true);
      lock.lock();
      cv_.wait(lock, [&] { return !paused_ || stop_ != StopKind::none; });
      lock.unlock();
      on_pause(false);
      lock.lock();
    }
    return stop_ == StopKind::none;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  bool paused_ = false;
  StopKind stop_ = StopKind::none;
};

}  // namespace gantry::daemon
