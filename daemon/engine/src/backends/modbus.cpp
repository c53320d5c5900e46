// "modbus": a drive on Modbus TCP or RTU (drivers/modbus_axis.h).
#include "context.h"
#include "drivers/config/modbus_config.h"

namespace gantry::daemon {

std::unique_ptr<hw::Axis> make_modbus_axis(BackendContext& c, const AxisConfig& a) {
  const auto m = drivers::config::parse_modbus_axis(c.params(a.backend, a.name), c.config_dir());
  return drivers::make_modbus_axis(a, m.axis, std::make_shared<drivers::ModbusLink>(m.link, a.name), m.map, c.clock);
}

}  // namespace gantry::daemon
