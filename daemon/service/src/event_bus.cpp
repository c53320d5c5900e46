#include "gantryd/service/event_bus.h"

#include <chrono>

namespace gantry::daemon {

void EventBus::publish(const std::string& type, nlohmann::json data) {
  {
    std::lock_guard lock(m_);
    events_.push_back({++seq_, type, std::move(data)});
    while (events_.size() > kKept) events_.pop_front();
  }
  cv_.notify_all();
}

std::vector<Event> EventBus::wait_after(std::uint64_t after, double timeout_s, std::uint64_t* missed) {
  std::unique_lock lock(m_);
  cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return seq_ > after || closed_; });
  std::vector<Event> out;
  const std::uint64_t first = events_.empty() ? seq_ + 1 : events_.front().seq;
  if (missed) *missed = first > after + 1 ? first - after - 1 : 0;
  for (const auto& e : events_)
    if (e.seq > after) out.push_back(e);
  return out;
}

std::uint64_t EventBus::last_seq() const {
  std::lock_guard lock(m_);
  return seq_;
}

void EventBus::close() {
  {
    std::lock_guard lock(m_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool EventBus::closed() const {
  std::lock_guard lock(m_);
  return closed_;
}

}  // namespace gantry::daemon
