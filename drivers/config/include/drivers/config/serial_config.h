#pragma once
// The JSON side of the serial drivers: a serial line ({"device", "baud", "parity", "data_bits",
// "stop_bits", "backend"}), a GRBL controller (/controllers/NAME) and a GRBL axis's backend.
#include "base/config_node.h"
#include "drivers/grbl.h"
#include "drivers/serial_link.h"

namespace gantry::drivers::config {

// The line settings, `defaults` where a key is absent; `with_backend` also reads
// "backend": "libserialport" (default) | "termios".
SerialOptions parse_serial(const ConfigNode& n, const SerialOptions& defaults, bool with_backend);

GrblOptions parse_grbl_controller(const ConfigNode& n);

struct GrblAxisConfig {
  std::string controller;  // its name in /controllers
  GrblAxisOptions axis;
};
GrblAxisConfig parse_grbl_axis(const ConfigNode& params);

}  // namespace gantry::drivers::config
