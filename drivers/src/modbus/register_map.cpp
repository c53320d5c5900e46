#include "drivers/register_map.h"

#include <cstdio>

namespace gantry::drivers {

std::string RegisterMap::alarm_text(std::uint32_t code) const {
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%X", code);
  const auto it = alarm_texts.find(code);
  return std::string(hex) + (it == alarm_texts.end() ? " (not in the map " + name + ")" : " " + it->second);
}

}  // namespace gantry::drivers
