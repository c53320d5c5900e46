#pragma once
// Drives the axes to poses: checks every target against the constraints first, and the path of the
// move from where the axes are (Constraints::check_path; if the direct path leaves the constraints,
// one arm moves first when both legs are clear, else the move is refused), moves only the axes
// not already in place, homes only axes that are not homed, waits with a timeout derived from the
// motion model, and recovers from faults (reconnect, reset alarm, re-home, stop after a timeout) up to
// measurement.move_retries times per axis and move before reporting what failed. A device that stops
// answering is reconnected with backoff within measurement.outage_budget_s (real time); a stop request
// ends that wait at once.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gantry/constraints.h"
#include "gantry/hw/axis.h"
#include "gantry/hw/clock.h"

namespace gantry::daemon {

struct Outage {
  std::string device;
  double gone_s = 0;  // [real s] from the fault to the device answering again
};

struct MotionReport {
  int axes_moved = 0;
  int retries = 0;
  std::vector<std::string> recovered;  // faults recovered from (the recovery succeeded), as text
  std::vector<Outage> outages;         // devices that stopped answering and came back
  std::vector<std::string> staged;     // moves made one arm at a time, and why
};

class MotionController {
 public:
  MotionController(const Constraints& constraints, std::vector<hw::Axis*> axes, hw::Clock& clock);

  hw::Status connect();
  // Homes the axes that are not homed (all together), then waits.
  hw::Status home(MotionReport* report = nullptr);
  // How long home() would take [s]: the slowest axis not homed, from where it reads to its switch
  // (at home_position; gantry::homing_time_s); 0 when every axis is homed or cannot be read.
  double homing_estimate_s();
  // Moves to `target` (axis units, /axes order). Refuses a target the constraints reject, with the reason.
  hw::Status move_to(const AxisValues& target, MotionReport* report = nullptr);
  // move_to(target); when the constraints refuse every way there from here, the shortest chain of
  // direct moves through `waypoints` (poses the constraints accept) that they clear (breadth first).
  hw::Status move_via(const AxisValues& target, const std::vector<AxisValues>& waypoints, MotionReport* report = nullptr);
  // Encoder read-back of every axis.
  hw::Result<AxisValues> positions();
  hw::Status stop_all();
  int homing_runs() const { return homing_runs_; }
  // The positions the axes went through since the last homing or restart_trail(): where the first
  // move started, then every target reached (each leg was cleared by the constraints, so the way
  // back along it is clear too).
  const std::vector<AxisValues>& trail() const { return trail_; }
  void restart_trail() { trail_.clear(); }
  // Asked before every move and homing and after every wait: once it returns true, the axes are
  // stopped and moves and homing end with FaultKind::stopped instead of being retried (abort and
  // emergency stop; the e-stop itself calls Axis::stop() from its own thread at once).
  void set_stop_request(std::function<bool()> stop_requested) { stop_requested_ = std::move(stop_requested); }

 private:
  hw::Status recover(hw::Axis& axis, const hw::Fault& f, MotionReport* report);
  hw::Status reconnect(hw::Axis& axis, const hw::Fault& f, MotionReport* report);
  // The move itself, with fault recovery (paths of retries after a re-homing are not checked again).
  // `from`: the positions just read (move_to's); read again on every retry.
  hw::Status move_direct(const AxisValues& target, MotionReport* report, std::optional<AxisValues> from = std::nullopt);
  hw::Status home_axes(const std::vector<hw::Axis*>& axes);
  std::size_t index_of(const std::string& device) const;  // axes_.size() if no axis has that name
  std::vector<AxisValues> trail_;
  const Constraints* c_;
  std::vector<hw::Axis*> axes_;
  hw::Status stopped();  // stops every axis; the fault that ends the move
  bool stop_requested() const { return stop_requested_ && stop_requested_(); }
  hw::Clock* clock_;
  int homing_runs_ = 0;
  std::function<bool()> stop_requested_;
};

}  // namespace gantry::daemon
