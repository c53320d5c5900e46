// "serial-light": a light controller with a line protocol described in config (drivers/serial_light.h).
#include "context.h"
#include "drivers/config/light_config.h"

namespace gantry::daemon {

std::unique_ptr<hw::Light> make_serial_light(BackendContext& c, const LightConfig& l) {
  const auto s = drivers::config::parse_serial_light(c.params(l.backend, "light"), c.config_dir());
  return drivers::make_serial_light(s.options, s.protocol, c.clock);
}

}  // namespace gantry::daemon
