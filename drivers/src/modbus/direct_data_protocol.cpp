// Direct data operation (Oriental Motor AZ style): one FC 16 write of the operation block (method,
// position, speed, rates, current, trigger) starts a move; homing, stop and alarm reset are edges of
// bits in the driver input command; the output status carries READY, HOME-END, MOVE, IN-POS and ALM-A.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "../text.h"
#include "drive_protocol.h"

namespace gantry::drivers {
namespace {

class DirectData final : public DriveProtocol {
 public:
  DirectData(ModbusLink& link, const RegisterMap& map) : link_(link), m_(map), d_(map.direct) {}

  hw::Status enable() override { return {}; }

  hw::Result<DriveStatus> status() override {
    auto v = read_values(link_, m_.word_order, {d_.output_status, m_.position, m_.alarm_code});
    if (!v) return v.fault();
    const std::uint32_t out = (*v)[0];
    DriveStatus s;
    s.position_counts = as_signed((*v)[1]);
    s.ready = bit(out, d_.bit_ready);
    s.moving = bit(out, d_.bit_move);
    s.in_position = bit(out, d_.bit_in_position);
    if (d_.bit_home_end >= 0) s.homed = bit(out, d_.bit_home_end);
    s.alarm = bit(out, d_.bit_alarm);
    s.alarm_code = (*v)[2];
    return s;
  }

  hw::Status move(std::int32_t target, double speed_cps, double accel_cps2) override {
    std::vector<std::uint16_t> block;
    for (const auto& field : d_.block) {
      std::uint32_t v = 0;
      if (field == "method") v = static_cast<std::uint32_t>(d_.method_absolute);
      else if (field == "position") v = static_cast<std::uint32_t>(target);
      else if (field == "speed") v = scaled(speed_cps, m_.velocity_scale);
      else if (field == "acceleration" || field == "deceleration") v = scaled(accel_cps2, m_.acceleration_scale);
      else if (field == "current") v = static_cast<std::uint32_t>(d_.operating_current);
      else if (field == "trigger") v = static_cast<std::uint32_t>(d_.trigger_value);
      if (const auto r = d_.ranges.find(field); r != d_.ranges.end() && (v < r->second.first || v > r->second.second))
        return hw::Fault{hw::FaultKind::invalid_argument, link_.device(),
                         "direct data " + field + " " + std::to_string(v) + " outside the drive's range [" + fixed(r->second.first, 0) +
                             ", " + fixed(r->second.second, 0) + "] (" + m_.file + " /direct_data/ranges/" + field + ")"};
      const auto w = pack32(v, m_.word_order);
      block.insert(block.end(), w.begin(), w.end());
    }
    return link_.write(d_.block_address, block);
  }

  // ZHOME (high-speed return-to-home) runs at the drive's own operating speed and rates, parameters
  // this driver neither writes nor reads (their addresses are not confirmed: docs/drivers.md).
  hw::Status home(int, double, double) override { return pulse(d_.bit_home); }
  std::string homing_note() const override {
    return "; the drive homes (ZHOME) at its own stored speed and rates, which the driver does not set: raise the drive's "
           "ZHOME operating speed so that it crosses the axis's travel within this time";
  }
  hw::Status stop() override { return pulse(d_.bit_stop); }
  hw::Status reset_alarm() override { return pulse(d_.bit_alarm_reset); }

 private:
  // The register value for a physical value; beyond 32 bits it saturates, and the range check refuses it.
  static std::uint32_t scaled(double v, double scale) {
    return static_cast<std::uint32_t>(std::clamp(std::round(std::abs(v) * scale), 1.0, 4294967295.0));
  }
  // The drive acts on the rising edge of an input bit: set it, then clear it.
  hw::Status pulse(int b) {
    if (auto s = write_value(link_, m_.word_order, d_.input_command, 1u << b); !s) return s;
    return write_value(link_, m_.word_order, d_.input_command, 0);
  }

  ModbusLink& link_;
  const RegisterMap& m_;
  const DirectDataMap& d_;
};

}  // namespace

std::unique_ptr<DriveProtocol> make_direct_data_protocol(ModbusLink& link, const RegisterMap& map) {
  return std::make_unique<DirectData>(link, map);
}

}  // namespace gantry::drivers
