// "sim": the simulated devices of sim/, in this process.
#include "context.h"
#include "sim/sim_axis.h"
#include "sim/sim_camera.h"
#include "sim/sim_light.h"
#include "sim/world.h"

namespace gantry::daemon {

std::unique_ptr<hw::Axis> make_sim_axis(BackendContext& c, const AxisConfig& a) {
  c.sim_world();
  return std::make_unique<sim::SimAxis>(c.world, a);
}

std::unique_ptr<hw::Camera> make_sim_camera(BackendContext& c, const CameraConfig& cam) {
  c.sim_world();
  return std::make_unique<sim::SimCamera>(c.world, cam);
}

std::unique_ptr<hw::Light> make_sim_light(BackendContext& c, const LightConfig& l) {
  c.sim_world();
  return std::make_unique<sim::SimLight>(c.world, l);
}

}  // namespace gantry::daemon
