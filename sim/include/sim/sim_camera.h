#pragma once
// A simulated machine-vision camera imaging the world (sim/world.h) through a sensor model: exposure
// and gain, shot noise, dark current, read noise, full-well saturation, black level, 12- or 16-bit
// quantisation, mono or RGGB Bayer, software trigger and grab with timeout, and dropped or corrupt
// frames when injected. Backend parameters (/camera/backend): sensitivity_e_per_us, full_well_e,
// read_noise_e, dark_current_e_per_s, e_per_dn, black_level_dn, readout_s.
#include <memory>
#include <optional>

#include "gantry/hw/camera.h"
#include "sim/world.h"

namespace gantry::sim {

struct SensorParams {
  double sensitivity_e_per_us = 0;  // electrons per microsecond per unit radiance
  double full_well_e = 0;
  double read_noise_e = 0;
  double dark_current_e_per_s = 0;
  double e_per_dn = 0;              // at 0 dB
  double black_level_dn = 0;
  double readout_s = 0;
};

// The simulated sensor's size limit: a frame of 4096 x 4096 px renders in seconds, 16384 x 16384
// took minutes (issue 30).
inline constexpr long kMaxSimCameraPixels = 4096L * 4096L;

class SimCamera final : public hw::Camera {
 public:
  SimCamera(std::shared_ptr<SimWorld> world, const CameraConfig& config);
  hw::Status connect() override;
  hw::Result<hw::DeviceInfo> info() override;
  hw::Result<hw::CameraLimits> limits() override;
  hw::Status set_exposure_us(double exposure_us) override;
  hw::Status set_gain_db(double gain_db) override;
  hw::Status set_region(const Region& r) override;
  hw::Status set_pixel_format(hw::PixelFormat f) override;
  hw::Status trigger() override;
  hw::Status standby() override { return {}; }  // it renders on demand: nothing streams
  hw::Result<hw::Frame> grab(double timeout_s) override;
  hw::Result<hw::CameraStats> stats() override;

  // One frame of region r as the sensor delivers it in `format` (values rescaled from the sensor's own
  // bit depth), its noise drawn from what it shows (SimWorld::noise_seed), `id` its number: the image
  // behind trigger() and behind the GigE Vision peer.
  // Lets the exposure and readout time pass on the world's clock.
  hw::Frame capture(const Region& r, double exposure_us, double gain_db, hw::PixelFormat format, std::uint64_t id);

 private:
  hw::Fault fault(hw::FaultKind k, std::string msg) const { return {k, "camera", std::move(msg)}; }
  hw::Status check_link() const;
  hw::Frame render(const Region& r, double exposure_us, double gain_db, hw::PixelFormat format, std::uint64_t id);

  std::shared_ptr<SimWorld> world_;
  const CameraConfig& config_;
  SensorParams sensor_;
  bool connected_ = false;
  double exposure_us_ = 0, gain_db_ = 0;
  Region region_;
  hw::PixelFormat format_;
  std::optional<hw::Frame> pending_;
  std::uint64_t next_id_ = 1;
  hw::CameraStats stats_;
};

}  // namespace gantry::sim
