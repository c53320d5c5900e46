#pragma once
// How a drive family is commanded over its register map (register_map.h): the protocol half of a
// Modbus axis. Positions in counts, speeds in counts/s, accelerations in counts/s^2. Handshakes within
// one call (a set-point acknowledge, a state transition) are bounded in real time.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/modbus_link.h"
#include "drivers/register_map.h"

namespace gantry::drivers {

struct DriveStatus {
  std::int32_t position_counts = 0;
  bool ready = false;         // enabled and able to move
  bool moving = false;
  bool in_position = false;   // the drive's own in-position / target-reached flag
  std::optional<bool> homed;  // when the drive says so itself
  bool homing = false;        // a homing run is in progress
  bool homing_error = false;
  bool alarm = false;
  std::uint32_t alarm_code = 0;
  std::optional<std::int32_t> following_error_counts;
};

// Bit b of a status or input word; a negative b (a bit the map does not have) is never set.
inline bool bit(std::uint32_t v, int b) { return b >= 0 && ((v >> b) & 1u) != 0; }

class DriveProtocol {
 public:
  virtual ~DriveProtocol() = default;
  // After (re)connecting: brings the drive into its operational state (CiA 402: operation enabled).
  virtual hw::Status enable() = 0;
  virtual hw::Result<DriveStatus> status() = 0;
  virtual hw::Status move(std::int32_t target_counts, double speed_cps, double acceleration_cps2) = 0;
  // direction -1: seek the negative end switch, +1: the positive one. A drive that homes at its own
  // stored parameters ignores speed and acceleration and says so in homing_note().
  virtual hw::Status home(int direction, double speed_cps, double acceleration_cps2) = 0;
  // What a homing timeout should add about how this drive homes ("" if it homes as written).
  virtual std::string homing_note() const { return ""; }
  virtual hw::Status stop() = 0;
  virtual hw::Status reset_alarm() = 0;
};

std::unique_ptr<DriveProtocol> make_direct_data_protocol(ModbusLink& link, const RegisterMap& map);
std::unique_ptr<DriveProtocol> make_cia402_protocol(ModbusLink& link, const RegisterMap& map);

// Reads the registers (one request when they span at most 125 registers) and returns their values,
// unpacked in the map's word order, in the order given. Absent registers read as 0.
hw::Result<std::vector<std::uint32_t>> read_values(ModbusLink& link, WordOrder order, const std::vector<Register>& regs);
hw::Status write_value(ModbusLink& link, WordOrder order, const Register& r, std::uint32_t value);

}  // namespace gantry::drivers
