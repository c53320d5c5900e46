#include "drivers/serial_link.h"
#include "../text.h"

#include <cstdio>

#include "gantry/hw/clock.h"
#include "serial_backends.h"

namespace gantry::drivers {

std::string describe_serial(const SerialOptions& o, const char* backend) {
  char b[300];
  std::snprintf(b, sizeof b, "serial %s %d %d%c%d (%s)", o.device.c_str(), o.baud, o.data_bits, o.parity, o.stop_bits, backend);
  return b;
}

std::unique_ptr<SerialLink> make_serial_link(const SerialOptions& o, std::string device) {
  return o.backend == SerialBackend::termios ? make_termios_link(o, std::move(device))
                                             : make_libserialport_link(o, std::move(device));
}

bool LineReader::has_line() const { return buffer_.find('\n') != std::string::npos; }

hw::Result<std::string> LineReader::read_line(double timeout_s) {
  const double end = hw::steady_now_s() + timeout_s;
  while (true) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    if (buffer_.size() > max_) {
      const std::string head = buffer_.substr(0, 40);
      buffer_.clear();
      return hw::Fault{hw::FaultKind::corrupt_data, "", "a line longer than " + std::to_string(max_) + " bytes (\"" + head + "...\")"};
    }
    const double left = end - hw::steady_now_s();
    if (left <= 0) return hw::Fault{hw::FaultKind::timeout, "", "no complete line within " + shortest(timeout_s) + " s"};
    auto got = link_.read_some(left);
    if (!got) return got.fault();
    buffer_ += got.value();
  }
}

}  // namespace gantry::drivers
