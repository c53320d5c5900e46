#pragma once
// The light source's controller (a serial line to an LED or halogen controller, or the simulation).
// Faults name the device "light" (status.h).
#include <string>

#include "gantry/hw/status.h"

namespace gantry::hw {

struct LightState {
  bool on = false;
  double intensity = 0;      // commanded level, fraction of full output in (0, 1]
  double on_time_s = 0;      // since it was last switched on (warm-up) [gantry s]
  bool lamp_ok = true;
  std::string fault_text;
};

class Light {
 public:
  virtual ~Light() = default;
  virtual Status connect() = 0;
  virtual Result<DeviceInfo> info() = 0;
  virtual Status set_on(bool on) = 0;
  // Refused outside (0, 1] with the value in the message.
  virtual Status set_intensity(double fraction) = 0;
  virtual Result<LightState> state() = 0;
};

}  // namespace gantry::hw
