#pragma once
// The JSON side of the Aravis camera: /camera/backend parameters.
#include "drivers/aravis_camera.h"
#include "gantry/config_reader.h"

namespace gantry::drivers::config {

AravisCameraOptions parse_aravis_camera(const ConfigNode& params);

}  // namespace gantry::drivers::config
