#pragma once
// Executes a plan on a gantry: connect, home (only axes not homed), dark frames (once per session),
// light on and warm-up, white-tile calibration (only when none is valid: older than
// white_tile.max_age_s or from another switch-on), then every pose: check the light, move (only axes
// not in place), read back, measure, convert. The sample's direction is the one reached (read-back
// FK), not the planned one. A fault that recovery cannot clear ends the scan with the error, every
// axis that still answers is stopped, and the samples measured so far are kept (and were handed to
// on_sample as they came).
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "brdf/rusinkiewicz.h"
#include "gantry/pose_planner.h"
#include "gantryd/engine/backends.h"
#include "gantryd/engine/measurement.h"
#include "gantryd/engine/motion_controller.h"
#include "gantryd/formats/scan_sample.h"

namespace gantry::daemon {

// How a job follows and steers a scan (all optional).
struct ScanHooks {
  // Each sample as soon as it is measured, before the next move (the journal appends it here).
  std::function<void(const ScanSample&)> on_sample;
  // Before each pose, with the samples measured so far (resumed ones included) and the total; false
  // ends the scan as stopped. A pause blocks in here (after the current sample).
  std::function<bool(int done, int total, const PlannedPose&)> before_pose;
  // The stage the scan enters: "preparing", "calibrating", "measuring", "parking".
  std::function<void(const std::string&)> on_stage;
  // While preparing, each step as it begins and the warm-up every few gantry seconds: the step
  // ("homing", "dark frames", "lamp warm-up"), its time left and the preparation's (the white-tile
  // calibration included) [gantry s].
  std::function<void(const std::string& step, double step_left_s, double preparation_left_s)> on_step;
  // Asked during moves (MotionController::set_stop_request): abort and emergency stop.
  std::function<bool()> stop_requested;
  // Plan indices (PlannedPose::index) measured before (a resumed scan): not measured again.
  std::set<int> done;
  // Asked before each pose: true ends the measuring there as a complete scan (the rest of the plan is
  // not measured; the early stop of QC jobs). The gantry parks as at the end of a scan.
  std::function<bool()> enough;
  // After the last pose (not after an early stop): plan indices to measure once more, each at most
  // once (their first values disagreed with the rest). They are measured as the others (checks,
  // calibration, a way there the constraints clear) and handed to on_sample with attempt 2.
  std::function<std::vector<int>()> remeasure;
};

struct ScanResult {
  std::vector<ScanSample> samples;   // measured by this run (not the resumed ones)
  std::optional<std::string> error;  // why the scan stopped early
  bool stopped = false;              // ended on request (abort, e-stop), not by a fault
  bool ended_early = false;          // ScanHooks::enough ended the measuring
  std::optional<Calibration> calibration;
  int calibrations_done = 0;         // in this scan (0 when the previous one was still valid)
  int homing_runs = 0;               // homing runs (initial, and after faults that lose the home)
  double homing_s = 0, warmup_s = 0, dark_s = 0, calibration_s = 0, move_s = 0, exposure_s = 0, total_s = 0;
  MotionReport motion;
  int frames_retried = 0;
  int measurements_retried = 0;  // samples measured once more because the first was unusable
};

class Scanner {
 public:
  // A scanner keeps what stays valid between scans (homing, dark frames, white-tile calibration).
  Scanner(const PosePlanner& planner, Devices& devices);
  ScanResult run(const Plan& plan, const ScanHooks& hooks = {});
  // Connects every device and configures the camera (a service at start; run() does it too).
  hw::Status connect();
  // Stops every axis now (the emergency stop; safe from another thread, hw/axis.h).
  hw::Status stop_all() { return motion_.stop_all(); }
  // Moves every axis to its home position (end of a scan), homing the axes first that need it;
  // `stop_requested` as in ScanHooks.
  hw::Status park(std::function<bool()> stop_requested = {});
  // The time before the first sample [gantry s], estimated without moving anything: homing the axes
  // not homed (MotionController::homing_estimate_s), the dark frames when there are none, the lamp's
  // warm-up left (all of it when the dark frames turn the lamp off), and the white-tile calibration
  // when none is valid (the moves to the tile pose and out, settling, one exposure).
  struct Preparation {
    double homing_s = 0, dark_s = 0, warmup_s = 0, calibration_s = 0;
    double total_s() const { return homing_s + dark_s + warmup_s + calibration_s; }
  };
  Preparation preparation_estimate();
  const std::optional<Calibration>& calibration() const { return calibration_; }
  Measurer& measurer() { return measurer_; }

 private:
  // park() at the end of a scan; when the constraints refuse the way home from where the scan ended
  // (a scan ended early, off the plan's last pose), the way goes through the poses the scan came by
  // and the plan's (MotionController::move_via).
  hw::Status park_along(const Plan& plan);
  hw::Status prepare(ScanResult& r, const ScanHooks& hooks);
  // Waits out the lamp's warm-up in steps, telling on_step and asking stop_requested between them.
  hw::Status warm_up(double warmup_s, Preparation& left, const ScanHooks& hooks);
  // Calibrates on the white tile unless the calibration holds for the lamp as `light` reads it.
  hw::Status ensure_calibration(ScanResult& r, const hw::LightState& light);
  // Whether the calibration holds for the lamp as it is: not too old, and the same switch-on.
  bool calibration_valid(const hw::LightState& light) const;
  // One pose: move (directly, or through the trail and the plan's poses when the direct move is
  // refused), read back, measure, convert. ready_to_measure() first.
  hw::Result<ScanSample> measure_pose(const PlannedPose& p, const Plan& plan, ScanResult& r);
  hw::Result<hw::LightState> light_state();
  // What ended a scan: the fault and the step it came in ("sample 3", "white-tile calibration").
  struct StepError {
    hw::Status status;
    std::string what;
  };
  // Before each pose, one reading of the light: a failed lamp ends the scan (as `what`), and its
  // on-time says whether the white-tile calibration holds or is done again.
  std::optional<StepError> ready_to_measure(ScanResult& r, const std::string& what);
  // Every pose not yet done, in the plan's order, until done or `enough`; `done` counts the samples.
  std::optional<StepError> measure_poses(const Plan& plan, const ScanHooks& hooks, ScanResult& r, int& done);
  // The poses `remeasure` names, once more each (attempt 2).
  std::optional<StepError> measure_again(const Plan& plan, const ScanHooks& hooks, ScanResult& r, int done);
  void stage(const char* name) const;
  const PosePlanner& planner_;
  const Kinematics& k_;
  const GantryConfig& g_;
  Devices& d_;
  MotionController motion_;
  Measurer measurer_;
  std::optional<Calibration> calibration_;
  std::function<void(const std::string&)> on_stage_;  // of the running scan
};

// The white-tile calibration geometry (/white_tile), rotated about the normal to the pose quickest to
// reach from `here` whose direct path is clear (else the quickest), the tile slid in; nullopt when
// none is reachable.
std::optional<AxisValues> white_tile_pose(const PosePlanner& planner, const GantryConfig& g, const AxisValues& here);
// `pose` with the tile slid out (/white_tile out_position), as after a calibration.
AxisValues white_tile_out(const GantryConfig& g, AxisValues pose);
// One white-tile calibration from `here` [s]: to the tile pose, the tile out again, settling after
// each move, one planning exposure; 0 when the geometry is unreachable.
double white_tile_time_s(const PosePlanner& planner, const GantryConfig& g, const AxisValues& here);

// Rusinkiewicz direction of the arms at read-back axis values.
brdf::HalfDiff measured_direction(const Kinematics& k, const AxisValues& axes);

}  // namespace gantry::daemon
