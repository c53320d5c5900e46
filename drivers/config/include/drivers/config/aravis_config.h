#pragma once
// The JSON side of the Aravis camera: /camera/backend parameters.
#include "base/config_node.h"
#include "drivers/aravis_camera.h"

namespace gantry::drivers::config {

AravisCameraOptions parse_aravis_camera(const ConfigNode& params);

}  // namespace gantry::drivers::config
