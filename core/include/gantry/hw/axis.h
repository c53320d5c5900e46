#pragma once
// One motion axis (a Modbus servo drive, one axis of a GRBL controller, or the simulation). Positions
// in the axis's unit from config: degrees (rotary) or millimetres (linear). Calls do not block except
// wait_*(); every call returns what failed.
#include <string>

#include "gantry/config.h"
#include "gantry/hw/status.h"

namespace gantry::hw {

struct AxisState {
  double position = 0;      // read back from the encoder [deg | mm]
  double target = 0;        // last commanded target
  bool connected = false;
  bool homed = false;
  bool moving = false;
  bool alarm = false;
  std::string alarm_text;   // the drive's own words, e.g. "following error 0.81 deg > 0.50"
};

class Axis {
 public:
  virtual ~Axis() = default;
  virtual const AxisConfig& config() const = 0;

  virtual Status connect() = 0;
  // Starts homing (seeks the end switch in the configured direction, then sets home_position).
  virtual Status start_homing() = 0;
  // Starts a move to an absolute position; refused outside the soft limits, when not homed, or in alarm.
  virtual Status start_move(double position) = 0;
  // Waits until the axis is still and in position (homing included), an alarm, or the timeout.
  virtual Status wait_idle(double timeout_s) = 0;
  virtual Result<AxisState> state() = 0;
  // Stops from any state (decelerating); allowed in alarm and while homing.
  virtual Status stop() = 0;
  // Clears a latched alarm; the axis may need homing again afterwards (state().homed).
  virtual Status reset_alarm() = 0;
};

}  // namespace gantry::hw
