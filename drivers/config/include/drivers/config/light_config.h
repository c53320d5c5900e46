#pragma once
// The JSON side of the serial light: a controller's line-protocol description (config/lights/*.json)
// and the light's /light/backend parameters.
#include <filesystem>
#include <memory>

#include "base/config_node.h"
#include "drivers/serial_light.h"

namespace gantry::drivers::config {

LightProtocol read_light_protocol(const std::filesystem::path& file);
LightProtocol parse_light_protocol(const nlohmann::json& doc, const std::filesystem::path& file);

struct SerialLightConfig {
  SerialLightOptions options;
  std::shared_ptr<const LightProtocol> protocol;
};
SerialLightConfig parse_serial_light(const ConfigNode& params, const std::filesystem::path& config_dir);

}  // namespace gantry::drivers::config
