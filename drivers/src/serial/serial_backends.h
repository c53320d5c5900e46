#pragma once
// The serial link backends (serial_link.h), one file each.
#include <memory>
#include <string>

#include "drivers/serial_link.h"

namespace gantry::drivers {

std::unique_ptr<SerialLink> make_termios_link(const SerialOptions& o, std::string device);
std::unique_ptr<SerialLink> make_libserialport_link(const SerialOptions& o, std::string device);
std::string describe_serial(const SerialOptions& o, const char* backend);

}  // namespace gantry::drivers
