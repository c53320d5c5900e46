#include "sim/sim_camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim_util.h"
#include "base/checksum.h"
#include "base/units.h"

namespace gantry::sim {
namespace {

// Mono sensors see a luminance-weighted mix (Rec. 709 weights).
constexpr double kMonoWeight[3] = {0.2126, 0.7152, 0.0722};

}  // namespace

SimCamera::SimCamera(std::shared_ptr<SimWorld> world, const CameraConfig& config)
    : world_(std::move(world)), config_(config) {
  const ConfigNode b(config.backend.params, world_->config().file, config.backend.pointer);
  b.only_keys({"type", "sensitivity_e_per_us", "full_well_e", "read_noise_e", "dark_current_e_per_s", "e_per_dn",
               "black_level_dn", "readout_s"});
  // Physical bounds of a scientific sensor (electrons, DN, seconds): denormal or astronomic values
  // parse as numbers but describe no camera, and make the noise model overflow or vanish.
  sensor_.sensitivity_e_per_us = b.range("sensitivity_e_per_us", 1e-6, 1e6);
  sensor_.full_well_e = b.range("full_well_e", 100, 1e8);
  sensor_.read_noise_e = b.at_most("read_noise_e", b.range("read_noise_e", 0, 0, 1e4), sensor_.full_well_e / 10);
  sensor_.dark_current_e_per_s = b.range("dark_current_e_per_s", 0, 0, 1e7);
  sensor_.e_per_dn = b.range("e_per_dn", 1e-3, 1e5);
  sensor_.black_level_dn = b.at_least("black_level_dn", b.number("black_level_dn", 0), 0);
  b.at_most("black_level_dn", sensor_.black_level_dn, (1 << config.bits) / 4.0);
  sensor_.readout_s = b.range("readout_s", 0.02, 0, 10);
  // Every pixel of a frame is rendered (light_samples x aperture_samples BRDF evaluations each).
  if (static_cast<long>(config.width_px) * config.height_px > kMaxSimCameraPixels)
    throw ConfigError(world_->config().file + ": /camera/width_px x height_px = " + std::to_string(config.width_px) + " x " +
                      std::to_string(config.height_px) + ": the simulated camera renders at most " +
                      std::to_string(kMaxSimCameraPixels) + " px (4096 x 4096)");
  exposure_us_ = config.exposure_min_us;
  region_ = {0, 0, config.width_px, config.height_px};
  format_ = pixel_format_of(config);
}

hw::Status SimCamera::check_link() const {
  if (!connected_) return fault(hw::FaultKind::disconnected, "not connected");
  return {};
}

hw::Status SimCamera::connect() {
  connected_ = true;
  return {};
}

hw::Result<hw::DeviceInfo> SimCamera::info() {
  if (auto s = check_link(); !s) return s.fault();
  return hw::DeviceInfo{"simulation", "simulated camera", "camera", "", "in-process"};
}

hw::Result<hw::CameraLimits> SimCamera::limits() {
  if (auto s = check_link(); !s) return s.fault();
  hw::CameraLimits l;
  l.width_px = config_.width_px;
  l.height_px = config_.height_px;
  l.exposure_min_us = config_.exposure_min_us;
  l.exposure_max_us = config_.exposure_max_us;
  l.gain_max_db = config_.gain_max_db;
  l.formats = {format_};
  return l;
}

hw::Status SimCamera::set_exposure_us(double e) {
  if (auto s = check_link(); !s) return s;
  if (!(e >= config_.exposure_min_us && e <= config_.exposure_max_us))
    return fault(hw::FaultKind::invalid_argument,
                 fmt("ExposureTime %.3f us outside [%g, %g]", e, config_.exposure_min_us, config_.exposure_max_us));
  exposure_us_ = e;
  return {};
}

hw::Status SimCamera::set_gain_db(double g) {
  if (auto s = check_link(); !s) return s;
  if (!(g >= 0 && g <= config_.gain_max_db))
    return fault(hw::FaultKind::invalid_argument, fmt("Gain %.3f dB outside [0, %g]", g, config_.gain_max_db));
  gain_db_ = g;
  return {};
}

hw::Status SimCamera::set_region(const Region& r) {
  if (auto s = check_link(); !s) return s;
  const bool bayer = config_.sensor == SensorKind::bayer_rggb;
  if (r.x < 0 || r.y < 0 || r.width < 1 || r.height < 1 || r.x + r.width > config_.width_px ||
      r.y + r.height > config_.height_px)
    return fault(hw::FaultKind::invalid_argument,
                 "region " + std::to_string(r.width) + "x" + std::to_string(r.height) + "+" + std::to_string(r.x) + "+" +
                     std::to_string(r.y) + " outside the sensor " + std::to_string(config_.width_px) + "x" +
                     std::to_string(config_.height_px));
  if (bayer && (r.x % 2 || r.y % 2 || r.width % 2 || r.height % 2))
    return fault(hw::FaultKind::invalid_argument, "Bayer sensors take even region offsets and sizes");
  region_ = r;
  return {};
}

hw::Status SimCamera::set_pixel_format(hw::PixelFormat f) {
  if (auto s = check_link(); !s) return s;
  if (f != format_)
    return fault(hw::FaultKind::invalid_argument, std::string("pixel format ") + hw::pixel_format_name(f) +
                                                      " not supported (this sensor gives " +
                                                      hw::pixel_format_name(format_) + ")");
  return {};
}

hw::Frame SimCamera::render(const Region& r, double t_us, double gain_db, hw::PixelFormat format, std::uint64_t id) {
  const double output = world_->light_output();
  // With the light off (dark frames) no radiance reaches the sensor: skip the scene.
  static const std::vector<std::array<float, 3>> kNone;
  const auto& rad = output > 0 ? world_->radiance(r) : kNone;
  const double gain = std::pow(10.0, gain_db / 20.0);
  const double max_dn = (1 << config_.bits) - 1;
  const int shift = hw::pixel_format_bits(format) - config_.bits;  // to the delivered bit depth
  const bool bayer = config_.sensor == SensorKind::bayer_rggb;
  hw::Frame f;
  f.id = id;
  f.region = r;
  f.format = format;
  f.exposure_us = t_us;
  f.gain_db = gain_db;
  f.pixels.resize(static_cast<std::size_t>(r.width) * r.height);
  // The noise follows what the frame shows (world.h, noise_seed), not its id.
  const double what[] = {t_us, gain_db, static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width),
                         static_cast<double>(r.height), static_cast<double>(format), output > 0 ? 1.0 : 0.0};
  const std::uint64_t seed = world_->noise_seed(brdf::checksum64(what, sizeof what), output > 0);
  // Each pixel draws one pair of normals, so row y starts at pair y * width: rows render in parallel
  // and the frame is the same whatever the thread count.
#pragma omp parallel for schedule(static) if (f.pixels.size() > 65536)
  for (int y = 0; y < r.height; ++y) {
    Gaussian g(seed, static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(r.width));
    for (int x = 0; x < r.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * r.width + x;
      double L;
      if (rad.empty()) {
        L = 0;
      } else if (bayer) {
        L = rad[i][hw::bayer_channel(r.x + x, r.y + y)];
      } else {
        L = kMonoWeight[0] * rad[i][0] + kMonoWeight[1] * rad[i][1] + kMonoWeight[2] * rad[i][2];
      }
      const double mean_e = L * output * sensor_.sensitivity_e_per_us * t_us + sensor_.dark_current_e_per_s * brdf::us_to_s(t_us);
      double e = mean_e + std::sqrt(std::max(mean_e, 0.0)) * g();  // shot noise (Gaussian limit of Poisson)
      e = std::clamp(e, 0.0, sensor_.full_well_e);
      e += sensor_.read_noise_e * g();
      const double dn = sensor_.black_level_dn + e * gain / sensor_.e_per_dn;
      const auto v = static_cast<std::uint32_t>(std::clamp(std::round(dn), 0.0, max_dn));
      f.pixels[i] = static_cast<std::uint16_t>(shift >= 0 ? v << shift : v >> -shift);
    }
  }
  f.checksum = hw::frame_checksum(f.pixels);
  return f;
}

hw::Frame SimCamera::capture(const Region& r, double exposure_us, double gain_db, hw::PixelFormat format, std::uint64_t id) {
  world_->clock().wait_s(brdf::us_to_s(exposure_us) + sensor_.readout_s);
  hw::Frame f = render(r, exposure_us, gain_db, format, id);
  f.timestamp_s = world_->clock().now_s();
  return f;
}

hw::Status SimCamera::trigger() {
  const InjectedFault injected = world_->faults().next("camera");
  if (injected == InjectedFault::disconnect) connected_ = false;
  if (auto s = check_link(); !s) return s;
  hw::Frame f = capture(region_, exposure_us_, gain_db_, format_, next_id_++);
  ++stats_.frames;
  if (injected == InjectedFault::dropped_frame) {
    ++stats_.dropped;
    pending_.reset();
    return {};
  }
  if (injected == InjectedFault::corrupt_frame)
    for (std::size_t i = 0; i < f.pixels.size(); i += 7) f.pixels[i] ^= 0x0A50;
  pending_ = std::move(f);
  return {};
}

hw::Result<hw::Frame> SimCamera::grab(double timeout_s) {
  if (auto s = check_link(); !s) return s.fault();
  if (!pending_) {
    world_->clock().wait_s(timeout_s);
    return fault(hw::FaultKind::timeout, fmt("no frame within %.2f s (%.0f dropped so far)", timeout_s,
                                             static_cast<double>(stats_.dropped)));
  }
  hw::Frame f = std::move(*pending_);
  pending_.reset();
  return f;
}

hw::Result<hw::CameraStats> SimCamera::stats() {
  if (auto s = check_link(); !s) return s.fault();
  return stats_;
}

}  // namespace gantry::sim
