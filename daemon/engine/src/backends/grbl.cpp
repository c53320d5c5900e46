// "grbl": one axis of a GRBL controller described in /controllers (drivers/grbl.h); the axes of one
// controller share it.
#include "context.h"
#include "drivers/config/serial_config.h"

namespace gantry::daemon {

std::unique_ptr<hw::Axis> make_grbl_axis(BackendContext& c, const AxisConfig& a) {
  const ConfigNode b = c.params(a.backend, a.name);
  const auto ax = drivers::config::parse_grbl_axis(b);
  auto& controller = c.grbl[ax.controller];
  if (!controller) {
    const ConfigNode root(c.config.raw, c.config.file);
    if (!root.has("controllers") || !root.child("controllers").has(ax.controller))
      b.fail("controller", "names no controller in /controllers");
    const BackendConfig cb{"grbl", root.child("controllers").child(ax.controller).json(), "/controllers/" + ax.controller};
    const ConfigNode cn = c.params(cb, ax.controller);
    if (cn.string("type") != "grbl") cn.fail("type", "must be \"grbl\" for axis " + a.name);
    controller = drivers::make_grbl_controller(drivers::config::parse_grbl_controller(cn), ax.controller);
  }
  for (const auto& other : c.config.axes) {
    if (&other == &a || other.backend.type != "grbl") continue;
    const auto o = drivers::config::parse_grbl_axis(ConfigNode(other.backend.params, c.config.file, other.backend.pointer));
    if (o.controller == ax.controller && o.axis.letter == ax.axis.letter && c.config.axis_index(other.name) < c.config.axis_index(a.name))
      b.fail("axis", "already driven by axis " + other.name + " on controller " + ax.controller);
  }
  return drivers::make_grbl_axis(a, ax.axis, controller, c.clock);
}

}  // namespace gantry::daemon
