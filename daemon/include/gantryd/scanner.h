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
#include <string>
#include <vector>

#include "brdf/rusinkiewicz.h"
#include "gantry/pose_planner.h"
#include "gantryd/backends.h"
#include "gantryd/measurement.h"
#include "gantryd/motion_controller.h"

namespace gantry::daemon {

struct ScanSample {
  int index = 0;                 // the direction's position in the plan's input
  brdf::HalfDiff planned;
  brdf::HalfDiff measured;       // from the read-back axes
  AxisValues planned_axes, read_back;
  bool swapped = false;
  Reflectance value;
  ChannelSignal signal;
  double move_time_s = 0;
};

struct ScanResult {
  std::vector<ScanSample> samples;
  std::optional<std::string> error;  // why the scan stopped early
  std::optional<Calibration> calibration;
  int calibrations_done = 0;         // in this scan (0 when the previous one was still valid)
  int homing_runs = 0;               // homing runs (initial, and after faults that lose the home)
  double homing_s = 0, warmup_s = 0, dark_s = 0, calibration_s = 0, move_s = 0, exposure_s = 0, total_s = 0;
  MotionReport motion;
  int frames_retried = 0;
};

class Scanner {
 public:
  Scanner(const PosePlanner& planner, Devices& devices);
  ScanResult run(const Plan& plan, const std::function<void(const ScanSample&)>& on_sample = {});
  // Moves every axis to its home position (end of a scan).
  hw::Status park();
  const std::optional<Calibration>& calibration() const { return calibration_; }

 private:
  hw::Status prepare(ScanResult& r);
  hw::Status ensure_calibration(ScanResult& r);
  hw::Result<hw::LightState> light_state();
  const PosePlanner& planner_;
  const Kinematics& k_;
  const GantryConfig& g_;
  Devices& d_;
  MotionController motion_;
  Measurer measurer_;
  std::optional<Calibration> calibration_;
};

// Rusinkiewicz direction of the arms at read-back axis values.
brdf::HalfDiff measured_direction(const Kinematics& k, const AxisValues& axes);

}  // namespace gantry::daemon
