#pragma once
// Events of the service (progress, state changes, scan ends) in order, for the live stream: each
// has a sequence number; a reader asks for the events after the last one it saw and waits for new ones.
// Keeps the last kKept events; a reader that fell further behind is told how many it missed.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gantry::daemon {

struct Event {
  std::uint64_t seq = 0;
  std::string type;     // progress | state | scan
  nlohmann::json data;
};

class EventBus {
 public:
  static constexpr std::size_t kKept = 1024;
  void publish(const std::string& type, nlohmann::json data);
  // Events with seq > after, waiting up to timeout_s for the first; `missed` counts those no longer kept.
  std::vector<Event> wait_after(std::uint64_t after, double timeout_s, std::uint64_t* missed = nullptr);
  std::uint64_t last_seq() const;
  // Wakes every waiting reader (shutdown).
  void close();
  bool closed() const;

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<Event> events_;
  std::uint64_t seq_ = 0;
  bool closed_ = false;
};

}  // namespace gantry::daemon
