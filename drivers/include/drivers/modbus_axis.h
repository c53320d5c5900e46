#pragma once
// A servo or stepper drive on Modbus (TCP or RTU) as a gantry axis: the register map says which
// protocol it speaks (register_map.h), the scale converts counts to degrees or millimetres. Moves are
// refused outside the soft limits, unhomed or in alarm; wait_idle polls the drive and checks the
// read-back against the commanded target (following error); a dropped link is reconnected by
// connect() and, within one call, by the link's retries. A drive that does not report whether it is
// homed must be homed again after every reconnect.
#include <memory>

#include "drivers/modbus_link.h"
#include "drivers/register_map.h"
#include "gantry/hw/axis.h"
#include "gantry/hw/clock.h"

namespace gantry::drivers {

struct ModbusAxisOptions {
  CountScale scale;                   // home_position is taken from the axis spec
  double following_error_limit = 0;   // [deg | mm] read-back against target; 0: 10 x the axis tolerance
  double poll_interval_s = 0.005;     // [real s] between status reads while waiting
  double start_timeout_s = 0.5;       // [real s] for the drive to report a commanded move
  double homing_speed_fraction = 0.5; // of max_velocity
};

std::unique_ptr<hw::Axis> make_modbus_axis(const hw::AxisSpec& spec, const ModbusAxisOptions& options,
                                           std::shared_ptr<ModbusLink> link, std::shared_ptr<const RegisterMap> map,
                                           std::shared_ptr<hw::Clock> clock);

}  // namespace gantry::drivers
