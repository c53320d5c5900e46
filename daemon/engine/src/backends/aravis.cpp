// "aravis": a GigE Vision (or USB3 Vision) camera through Aravis (drivers/aravis_camera.h).
#include "context.h"
#include "drivers/config/aravis_config.h"

namespace gantry::daemon {

std::unique_ptr<hw::Camera> make_aravis_camera(BackendContext& c, const CameraConfig& cam) {
  return drivers::make_aravis_camera(drivers::config::parse_aravis_camera(c.params(cam.backend, "camera")), c.clock);
}

}  // namespace gantry::daemon
