#pragma once
// A serial line to a controller: libserialport for real ports (USB adapters, RS-232/485 cards) or
// POSIX termios for pseudo-terminals (libserialport 0.1.1 refuses them), chosen by "backend" in the
// config. Reads and writes take a real-time timeout and return what failed, named for `device`.
#include <memory>
#include <string>
#include <string_view>

#include "gantry/hw/status.h"

namespace gantry::drivers {

enum class SerialBackend { libserialport, termios };

struct SerialOptions {
  std::string device;   // e.g. /dev/ttyUSB0
  int baud = 115200;
  char parity = 'N';    // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
  SerialBackend backend = SerialBackend::libserialport;
};

class SerialLink {
 public:
  virtual ~SerialLink() = default;
  virtual hw::Status open() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  virtual hw::Status write(std::string_view bytes, double timeout_s) = 0;
  // What arrives within timeout_s: at least one byte, or a timeout fault.
  virtual hw::Result<std::string> read_some(double timeout_s) = 0;
  virtual void discard_input() = 0;
  virtual std::string describe() const = 0;  // "serial /dev/ttyUSB0 115200 8N1 (termios)"
};

std::unique_ptr<SerialLink> make_serial_link(const SerialOptions& options, std::string device);

// Splits what a link delivers into lines ('\n'-terminated; a '\r' before it is dropped).
class LineReader {
 public:
  explicit LineReader(SerialLink& link, std::size_t max_line = 512) : link_(link), max_(max_line) {}
  // The next line, or the link's fault, a timeout, or corrupt_data for a line longer than max_line.
  hw::Result<std::string> read_line(double timeout_s);
  // A line already received, without waiting (nullopt if none is complete).
  bool has_line() const;
  void clear() { buffer_.clear(); }

 private:
  SerialLink& link_;
  std::size_t max_;
  std::string buffer_;
};

}  // namespace gantry::drivers
