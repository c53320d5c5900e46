#include "gantryd/engine/motion_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

#include "gantry/hw/reconnect.h"
#include "gantry/motion.h"

namespace gantry::daemon {

MotionController::MotionController(const Constraints& c, std::vector<hw::Axis*> axes, hw::Clock& clock)
    : c_(&c), axes_(std::move(axes)), clock_(&clock) {}

hw::Status MotionController::connect() {
  for (auto* a : axes_)
    if (auto s = a->connect(); !s) return s;
  return {};
}

hw::Status MotionController::stopped() {
  std::string text = "stop requested";
  if (auto s = stop_all(); !s) text += "; stopping the axes: " + s.fault().describe();
  return hw::Fault{hw::FaultKind::stopped, "motion", text};
}

hw::Status MotionController::home_axes(const std::vector<hw::Axis*>& axes) {
  if (axes.empty()) return {};
  if (stop_requested()) return stopped();
  ++homing_runs_;
  trail_.clear();
  double longest = 0;
  for (auto* a : axes) {
    if (auto s = a->start_homing(); !s) return s;
    const auto& cfg = a->spec();
    // Worst case: from one end of the travel.
    longest = std::max(longest, homing_time_s(cfg, cfg.max - cfg.min));
  }
  for (auto* a : axes) {
    const auto s = a->wait_idle(longest * 2 + c_->kinematics().config().measurement.move_timeout_margin_s);
    if (stop_requested()) return stopped();
    if (!s) return s;
  }
  return {};
}

hw::Status MotionController::home(MotionReport* report) {
  std::vector<hw::Axis*> need;
  for (auto* a : axes_) {
    auto st = a->state();
    if (!st && st.fault().kind == hw::FaultKind::disconnected) {
      if (auto s = a->connect(); !s) return s;
      st = a->state();
    }
    if (!st) return st.status();
    if (st->alarm) {
      if (auto s = a->reset_alarm(); !s) return s;
      if (report) report->recovered.push_back(a->spec().name + ": alarm reset before homing (" + st->alarm_text + ")");
    }
    if (!st->homed) need.push_back(a);
  }
  return home_axes(need);
}

double MotionController::homing_estimate_s() {
  double longest = 0;
  for (auto* a : axes_) {
    const auto st = a->state();
    if (!st || st->homed) continue;
    const auto& cfg = a->spec();
    // The switch sits where homing leaves the axis (home_position).
    const double to_switch = std::min(std::abs(cfg.home_position - st->position), cfg.max - cfg.min);
    longest = std::max(longest, homing_time_s(cfg, to_switch));
  }
  return longest;
}

std::size_t MotionController::index_of(const std::string& device) const {
  std::size_t i = 0;
  while (i < axes_.size() && axes_[i]->spec().name != device) ++i;
  return i;
}

hw::Result<AxisValues> MotionController::positions() {
  AxisValues v;
  for (auto* a : axes_) {
    auto st = a->state();
    if (!st) return st.fault();
    v.push_back(st->position);
  }
  return v;
}

hw::Status MotionController::stop_all() {
  hw::Status first;
  for (auto* a : axes_) {
    auto s = a->stop();
    if (!s && first.ok()) first = s;
  }
  return first;
}

// Reconnects with backoff within the outage budget (hw/reconnect.h); an outage the device comes
// back from is reported with how long it was gone.
hw::Status MotionController::reconnect(hw::Axis& a, const hw::Fault& f, MotionReport* report) {
  const double budget_s = c_->kinematics().config().measurement.outage_budget_s;
  const auto r = hw::reconnect_with_backoff(
      [&a]() -> hw::Status {
        if (auto s = a.connect(); !s) return s;
        if (auto st = a.state(); !st) return st.fault();
        return {};
      },
      budget_s, [this] { return stop_requested(); });
  if (r.status) {
    if (report) report->outages.push_back({a.spec().name, r.gone_s});
    return {};
  }
  if (r.status.fault().kind == hw::FaultKind::stopped) return stopped();
  hw::Fault last = r.status.fault().device.empty() ? f : r.status.fault();
  char b[160];
  std::snprintf(b, sizeof b, " (gone for %.1f s, beyond the outage budget of %.1f s, /measurement/outage_budget_s)", r.gone_s, budget_s);
  last.message += b;
  return last;
}

hw::Status MotionController::recover(hw::Axis& a, const hw::Fault& f, MotionReport* report) {
  if (report) ++report->retries;
  auto attempt = [&]() -> hw::Status {
    switch (f.kind) {
      case hw::FaultKind::disconnected:
        return reconnect(a, f, report);
      case hw::FaultKind::timeout:
        if (auto s = a.stop(); !s) return s;
        [[fallthrough]];
      case hw::FaultKind::alarm:
      case hw::FaultKind::not_ready: {
        if (auto s = a.reset_alarm(); !s) return s;
        auto st = a.state();
        if (!st) return st.status();
        if (!st->homed) return home_axes({&a});
        return {};
      }
      default:
        return f;  // invalid arguments and the rest are not retried
    }
  };
  hw::Status s = attempt();
  if (s && report) report->recovered.push_back(f.describe());  // only what was recovered from
  return s;
}

hw::Status MotionController::move_to(const AxisValues& target, MotionReport* report) {
  if (const Check c = c_->check_axes(target); !c)
    return hw::Fault{hw::FaultKind::invalid_argument, "planner", "move refused: " + c.reason};
  hw::Result<AxisValues> pos = positions();
  for (int i = 0; !pos && i < 3; ++i) {
    const std::size_t failing = index_of(pos.fault().device);
    if (failing == axes_.size()) return pos.fault();
    if (auto s = recover(*axes_[failing], pos.fault(), report); !s) return s;
    pos = positions();
  }
  if (!pos) return pos.fault();
  if (trail_.empty()) trail_.push_back(pos.value());
  auto leg = [&](const AxisValues& to, std::optional<AxisValues> from) {
    hw::Status s = move_direct(to, report, std::move(from));
    if (s) trail_.push_back(to);
    return s;
  };
  const Check direct = c_->check_path(pos.value(), target);
  if (direct) return leg(target, pos.value());
  // One arm at a time (the other axes with the first), in either order, if both legs are clear.
  const Kinematics& k = c_->kinematics();
  const auto roles = k.geometry().roles();
  for (const char* first : {"light_", "camera_"}) {
    AxisValues mid = target;
    for (std::size_t j = 0; j < roles.size(); ++j)
      if (std::string_view(roles[j].name).rfind(first, 0) != 0) mid[k.joint_axes()[j]] = pos.value()[k.joint_axes()[j]];
    if (c_->check_axes(mid) && c_->check_path(pos.value(), mid) && c_->check_path(mid, target)) {
      if (report) report->staged.push_back(std::string("moved the ") + first + "arm first: " + direct.reason);
      if (auto s = leg(mid, pos.value()); !s) return s;
      return leg(target, std::nullopt);
    }
  }
  return hw::Fault{hw::FaultKind::invalid_argument, "planner", "move refused: " + direct.reason + " (and one arm at a time)"};
}

hw::Status MotionController::move_via(const AxisValues& target, const std::vector<AxisValues>& waypoints, MotionReport* report) {
  hw::Status s = move_to(target, report);
  if (s || s.fault().kind != hw::FaultKind::invalid_argument) return s;
  auto pos = positions();
  if (!pos) return pos.fault();
  std::vector<AxisValues> nodes{pos.value()};
  for (const auto& w : waypoints)
    if (c_->check_axes(w)) nodes.push_back(w);
  nodes.push_back(target);
  const std::size_t goal = nodes.size() - 1;
  std::vector<std::size_t> from(nodes.size(), nodes.size());
  std::vector<std::size_t> queue{0};
  from[0] = 0;
  for (std::size_t q = 0; q < queue.size() && from[goal] == nodes.size(); ++q)
    for (std::size_t j = 1; j < nodes.size(); ++j)
      if (from[j] == nodes.size() && c_->check_path(nodes[queue[q]], nodes[j])) {
        from[j] = queue[q];
        queue.push_back(j);
      }
  if (from[goal] == nodes.size()) return s;
  std::vector<std::size_t> chain;
  for (std::size_t v = goal; v != 0; v = from[v]) chain.push_back(v);
  if (report) report->staged.push_back("went by " + std::to_string(chain.size() - 1) + " waypoint(s): " + s.fault().message);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it)
    if (auto m = move_to(nodes[*it], report); !m) return m;
  return {};
}

hw::Status MotionController::move_direct(const AxisValues& target, MotionReport* report, std::optional<AxisValues> from) {
  const GantryConfig& g = c_->kinematics().config();
  const int retries = g.measurement.move_retries;
  // Each axis may fail `retries` times within one move before the move is given up.
  std::vector<int> failures(axes_.size(), 0);
  auto handle = [&](std::size_t i, const hw::Fault& f) -> hw::Status {
    if (++failures[i] > retries) {
      hw::Fault last = f;
      last.message += " (after " + std::to_string(retries) + " retries)";
      return last;
    }
    return recover(*axes_[i], f, report);
  };
  while (true) {
    if (stop_requested()) return stopped();
    hw::Result<AxisValues> pos = from ? hw::Result<AxisValues>(*std::exchange(from, std::nullopt)) : positions();
    if (!pos) {
      const std::size_t i = index_of(pos.fault().device);
      if (i == axes_.size()) return pos.fault();
      if (auto s = handle(i, pos.fault()); !s) return s;
      continue;
    }
    // Only the axes not already in position move.
    std::vector<std::size_t> moving;
    double planned = 0;
    bool failed = false;
    for (std::size_t i = 0; i < axes_.size() && !failed; ++i) {
      const auto& cfg = g.axes[i];
      if (std::abs(pos.value()[i] - target[i]) <= cfg.tolerance) continue;
      if (auto s = axes_[i]->start_move(target[i]); !s) {
        stop_all().ok();
        if (auto r = handle(i, s.fault()); !r) return r;
        failed = true;
        break;
      }
      moving.push_back(i);
      planned = std::max(planned, trapezoid_time_s(target[i] - pos.value()[i], cfg.max_velocity, cfg.acceleration));
    }
    if (failed) continue;
    const double timeout = planned * 2 + g.measurement.move_timeout_margin_s;
    for (const std::size_t i : moving) {
      const auto s = axes_[i]->wait_idle(timeout);
      if (stop_requested()) return stopped();
      if (!s) {
        stop_all().ok();
        if (auto r = handle(i, s.fault()); !r) return r;
        failed = true;
        break;
      }
    }
    if (failed) continue;
    if (report) report->axes_moved += static_cast<int>(moving.size());
    if (!moving.empty()) clock_->wait_s(g.measurement.settle_s);
    if (stop_requested()) return stopped();
    return {};
  }
}

}  // namespace gantry::daemon
