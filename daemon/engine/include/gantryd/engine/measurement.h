#pragma once
// From frames to calibrated BRDF samples (docs/measurement.md).
//
// Signal of pixel j, merged over the exposure brackets b where it is not saturated (HDR):
//   S_j = sum_b (DN_jb - D_j(t_b)) / sum_b (g_b t_b)              [DN per microsecond at unit gain]
// with the dark frame D_j(t) = B_j + C_j t fitted per pixel from dark frames at two exposures (light
// off). Per channel: the mean over the ROI pixels of that channel, and its standard error.
// White-tile calibration at a known geometry gives per channel
//   K_c = S_tile,c / (f_tile,c(theta_o) cos theta_i)
// and a sample measured at light zenith theta_i then has f_r,c = S_c / (K_c cos theta_i), with
// sigma_f / f = sqrt((sigma_S / S)^2 + (sigma_K / K)^2). Both use the read-back pose.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gantry/camera_model.h"
#include "gantry/config.h"
#include "gantry/hw/camera.h"
#include "gantry/hw/clock.h"
#include "gantry/kinematics.h"
#include "gantryd/formats/scan_sample.h"

namespace gantry::daemon {


struct Calibration {
  std::array<double, 3> k{};        // K_c
  std::array<double, 3> k_sigma{};
  double time_s = 0;                // gantry clock when measured
  double light_on_since_s = 0;      // light switch-on it belongs to
  double light_zenith_deg = 0, camera_zenith_deg = 0;
};

// The exposures of the dark frames [s]: /measurement/dark_frames at the shortest exposure and as many
// at the longest up to 1 s (readout and transfer not included).
double dark_frames_time_s(const GantryConfig& g);

class Measurer {
 public:
  Measurer(const GantryConfig& config, const Kinematics& kinematics, hw::Camera& camera, hw::Clock& clock);

  hw::Status configure();  // pixel format and gain
  // Dark frames at two exposures over the window every region of interest falls in (roi_window); the
  // light must be off.
  hw::Status measure_dark();
  bool has_dark() const { return !dark_offset_.empty(); }
  // The exposures measure_dark() takes [s] (dark_frames_time_s).
  double dark_estimate_s() const;
  // Brackets exposures until the ROI (seen from the read-back pose `axes`) is well exposed, merges.
  hw::Result<ChannelSignal> measure(const AxisValues& axes);
  int frames_retried() const { return frames_retried_; }
  // Called with every frame measure() merges (the raw frames a scan keeps when asked).
  void set_frame_sink(std::function<void(const hw::Frame&)> sink) { frame_sink_ = std::move(sink); }

 private:
  // A pixel of the region of interest: in the frame, in the dark frames (dark_index), and its colour
  // (-1 mono).
  struct RoiPixel {
    std::size_t local, dark;
    int channel;
  };
  // Sensor pixel (u, v) in the dark arrays; outside their window, the last entry (the window's mean).
  std::size_t dark_index(int u, int v) const;
  hw::Result<hw::Frame> capture(double exposure_us);
  std::vector<RoiPixel> roi_pixels(const Region& r, const CameraPose& pose) const;
  // Exposure brackets until well exposed; sums each pixel's dark-subtracted DN and exposure into num and den.
  hw::Status bracket(const std::vector<RoiPixel>& roi, std::vector<double>& num, std::vector<double>& den, ChannelSignal& out);
  const GantryConfig& g_;
  const Kinematics& k_;
  hw::Camera& camera_;
  hw::Clock& clock_;
  std::vector<float> dark_offset_, dark_rate_;  // B_j [DN], C_j [DN/us] over dark_window_, then its mean
  Region dark_window_{};
  Region region_{};
  int frames_retried_ = 0;
  std::function<void(const hw::Frame&)> frame_sink_;
};

// f_r and 1-sigma per channel from a signal, the calibration and the read-back light zenith.
Reflectance to_reflectance(const ChannelSignal& s, const Calibration& c, double light_zenith_rad);

// The calibration from a white-tile signal at read-back zeniths, or a `calibration` fault when it
// fails check_calibration.
hw::Result<Calibration> calibrate(const ChannelSignal& tile, const TileConfig& t, double light_zenith_rad,
                                  double view_zenith_rad);

// Plausibility of a white-tile calibration (docs/measurement.md): every K_c finite and above 0, known
// to within kMaxCalibrationRelSigma, the tile well exposed, and the channels of a white tile within
// kMaxCalibrationChannelRatio of one another.
inline constexpr double kMaxCalibrationRelSigma = 0.05;
inline constexpr double kMaxCalibrationChannelRatio = 20;
hw::Status check_calibration(const Calibration& c, const ChannelSignal& tile);

}  // namespace gantry::daemon
