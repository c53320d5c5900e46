#pragma once
// Emulated Modbus drives: the register behaviour of a drive family over a simulated axis (sim::SimAxis,
// which gives the motion model, limits and injected motion faults); the speed and rates written to the
// drive set the simulated move's profile, in the family's own units.
// The addresses and bits are written here from the families' manuals, not read from the register-map
// files the driver uses (config/drives/), so that a mistake in a map file shows up as a failing test.
//   az_drive:     Oriental Motor AZ-style direct data operation (block at 0x0058, input command
//                 0x007C, output status 0x007E, alarm 0x0080, feedback position 0x00CC)
//   cia402_drive: CiA 402 objects in a holding-register block at 0x0100 (config/drives/cia402.json)
// A drive alarm raised with raise_alarm() (or a stalled simulated move) latches until the alarm reset.
#include <cstdint>
#include <memory>
#include <mutex>

#include "gantry/hw/axis.h"
#include "gantry/hw/count_scale.h"
#include "sim/peers/modbus_server.h"
#include "sim/sim_axis.h"

namespace gantry::sim::peers {

class DrivePeer : public RegisterDevice {
 public:
  // Latches a drive alarm with the family's code (stops the axis).
  virtual void raise_alarm(std::uint32_t code) = 0;

 protected:
  // Connects the axis; counts convert by `scale`, whose home position is the axis's.
  DrivePeer(std::shared_ptr<SimAxis> axis, hw::CountScale scale) : axis_(std::move(axis)), scale_(scale) {
    scale_.home_position = axis_->spec().home_position;
    axis_->connect().ok();
  }
  // Sets the next move's profile from register values in counts/s and counts/s^2.
  void set_profile_counts(double velocity_cps, double acceleration_cps2, double homing_velocity_cps = 0) {
    const double c = scale_.counts_per_unit;
    axis_->set_profile(velocity_cps / c, acceleration_cps2 / c, homing_velocity_cps / c);
  }
  std::shared_ptr<SimAxis> axis_;
  hw::CountScale scale_;
  std::mutex mutex_;
};

std::shared_ptr<DrivePeer> make_az_drive(std::shared_ptr<SimAxis> axis, hw::CountScale scale);
std::shared_ptr<DrivePeer> make_cia402_drive(std::shared_ptr<SimAxis> axis, hw::CountScale scale);

}  // namespace gantry::sim::peers
