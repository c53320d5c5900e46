#pragma once
// One Modbus client connection (libmodbus): TCP to host:port or RTU over a serial device, one slave
// id, response and byte timeouts, bounded retries. Calls are serialised (several axes may share an RTU
// bus) and each returns what failed, named for `device` (the config name of the axis using it):
//   disconnected  the connection is gone or cannot be made, or no reply came within response_timeout_s
//                 to any attempt (the drive is off or the line is down); reconnected on the next call
//   corrupt_data  a reply failed its checks (bad CRC, wrong slave, wrong length), after every retry
//   failed        the slave answered with a Modbus exception (code and name in the message)
// A call lasts at most (retries + 1) x response_timeout_s in real time (the link timeout), plus the
// connect time of a reconnect, which is bounded by response_timeout_s too.
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "gantry/hw/status.h"

namespace gantry::drivers {

struct ModbusTcp {
  std::string host = "127.0.0.1";
  int port = 502;
};

struct ModbusRtu {
  std::string device;  // e.g. /dev/ttyUSB0 (a pseudo-terminal works too)
  int baud = 19200;
  char parity = 'E';   // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
};

struct ModbusLinkOptions {
  std::variant<ModbusTcp, ModbusRtu> transport;
  int slave = 1;                    // 1..247
  double response_timeout_s = 0.2;  // [real s]
  double byte_timeout_s = 0.05;     // [real s] between the bytes of one reply
  int retries = 2;                  // further attempts after a timeout, a bad reply or a lost link
};

class ModbusLink {
 public:
  ModbusLink(ModbusLinkOptions options, std::string device);
  ~ModbusLink();
  ModbusLink(const ModbusLink&) = delete;
  ModbusLink& operator=(const ModbusLink&) = delete;

  hw::Status connect();
  void close();
  bool connected() const;
  // Holding registers (FC 03), at most 125 at once.
  hw::Result<std::vector<std::uint16_t>> read(int address, int count);
  // FC 16 (write multiple registers), at most 123 at once.
  hw::Status write(int address, const std::vector<std::uint16_t>& values);
  // "tcp 127.0.0.1:502 slave 1" or "rtu /dev/ttyUSB0 19200 8E1 slave 1".
  std::string describe() const;
  const ModbusLinkOptions& options() const;
  const std::string& device() const;
  // Requests sent and attempts repeated since construction.
  long requests() const;
  long retried() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gantry::drivers
