#include "gantryd/engine/measurement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "base/units.h"

namespace gantry::daemon {
namespace {

constexpr double kRoiShrink = 0.9;              // pixels within 0.9 r of the centre (edge pixels straddle it)
constexpr double kSaturatedShare = 0.005;       // more saturated ROI pixels than this: shorter exposure
constexpr double kTargetFraction = 0.6;         // aim for the 99th percentile here when lengthening
constexpr int kDarkMarginPx = 8;                // the dark frames' window beyond every ROI region

}  // namespace

Measurer::Measurer(const GantryConfig& g, const Kinematics& k, hw::Camera& camera, hw::Clock& clock)
    : g_(g), k_(k), camera_(camera), clock_(clock) {}

hw::Status Measurer::configure() {
  if (auto s = camera_.connect(); !s) return s;
  if (auto s = camera_.set_pixel_format(pixel_format_of(g_.camera)); !s) return s;
  if (auto s = camera_.set_gain_db(g_.measurement.gain_db); !s) return s;
  region_ = {};
  return {};
}

hw::Result<hw::Frame> Measurer::capture(double exposure_us) {
  hw::Fault last;
  for (int attempt = 0; attempt <= g_.measurement.grab_retries; ++attempt) {
    if (attempt > 0) ++frames_retried_;
    hw::Status s = camera_.set_exposure_us(exposure_us);
    if (s) s = camera_.trigger();
    if (s) {
      auto f = camera_.grab(brdf::us_to_s(exposure_us) + 2.0);
      if (f) {
        const auto& fr = f.value();
        if (fr.region == region_ && fr.pixels.size() == static_cast<std::size_t>(region_.width) * region_.height &&
            hw::frame_checksum(fr.pixels) == fr.checksum)
          return f;
        last = {hw::FaultKind::corrupt_data, "camera", "frame " + std::to_string(fr.id) + " failed its checks"};
        continue;
      }
      s = f.status();
    }
    last = s.fault();
    if (last.kind == hw::FaultKind::invalid_argument) return last;
    if (last.kind == hw::FaultKind::disconnected) {
      const Region r = region_;
      if (auto c = configure(); !c) return c.fault();
      if (auto c = camera_.set_region(r); !c) return c.fault();
      region_ = r;
    }
  }
  last.message += " (after " + std::to_string(g_.measurement.grab_retries) + " retries)";
  return last;
}

namespace {
// The two exposures of the dark frames [us]: the shortest, and the longest up to 1 s (dark current is
// linear in time, so two suffice for offset and rate).
std::pair<double, double> dark_exposures_us(const CameraConfig& c) { return {c.exposure_min_us, std::min(c.exposure_max_us, 1e6)}; }
}  // namespace

double dark_frames_time_s(const GantryConfig& g) {
  const auto [ta, tb] = dark_exposures_us(g.camera);
  return g.measurement.dark_frames * brdf::us_to_s(ta + tb);
}

double Measurer::dark_estimate_s() const { return dark_frames_time_s(g_); }

hw::Status Measurer::measure_dark() {
  // Over the window any later region of interest falls in (the lamp is off now and its warm-up is
  // long: the frames cannot wait for the poses), kDarkMarginPx beyond, for the read-back pose's error.
  const Region window = roi_window(g_.camera, g_.sample, 2 + kDarkMarginPx);
  if (auto s = camera_.set_region(window); !s) return s;
  region_ = window;
  const auto [ta, tb] = dark_exposures_us(g_.camera);
  const std::size_t n = static_cast<std::size_t>(window.width) * window.height;
  std::vector<double> da(n, 0), db(n, 0);
  for (auto [t, acc] : {std::pair{ta, &da}, std::pair{tb, &db}}) {
    for (int k = 0; k < g_.measurement.dark_frames; ++k) {
      auto f = capture(t);
      if (!f) return f.fault();
      for (std::size_t j = 0; j < n; ++j) (*acc)[j] += f->pixels[j];
    }
  }
  dark_offset_.resize(n);
  dark_rate_.resize(n);
  const double inv = 1.0 / g_.measurement.dark_frames;
  double offset_sum = 0, rate_sum = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double a = da[j] * inv, b = db[j] * inv;
    dark_rate_[j] = static_cast<float>((b - a) / (tb - ta));
    dark_offset_[j] = static_cast<float>(a - dark_rate_[j] * ta);
    offset_sum += dark_offset_[j];
    rate_sum += dark_rate_[j];
  }
  dark_window_ = window;
  // The window's mean: for a pixel outside it (a read-back pose far from any the gantry reaches).
  dark_offset_.push_back(static_cast<float>(offset_sum / static_cast<double>(n)));
  dark_rate_.push_back(static_cast<float>(rate_sum / static_cast<double>(n)));
  return {};
}

std::size_t Measurer::dark_index(int u, int v) const {
  const Region& w = dark_window_;
  if (!w.contains(u, v)) return dark_offset_.size() - 1;
  return static_cast<std::size_t>(v - w.y) * w.width + (u - w.x);
}

std::vector<Measurer::RoiPixel> Measurer::roi_pixels(const Region& r, const CameraPose& pose) const {
  const CameraConfig& cam = g_.camera;
  std::vector<RoiPixel> roi;
  const double r2 = std::pow(kRoiShrink * g_.sample.roi_radius_mm, 2);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const auto p = sample_point(cam, pose, r.x + x + 0.5, r.y + y + 0.5);
      if (!p || p->head<2>().squaredNorm() > r2) continue;
      roi.push_back({static_cast<std::size_t>(y) * r.width + x, dark_index(r.x + x, r.y + y),
                     cam.sensor == SensorKind::mono ? -1 : hw::bayer_channel(r.x + x, r.y + y)});
    }
  return roi;
}

hw::Status Measurer::bracket(const std::vector<RoiPixel>& roi, std::vector<double>& num, std::vector<double>& den, ChannelSignal& out) {
  const CameraConfig& cam = g_.camera;
  const double max_dn = (1 << cam.bits) - 1;
  const double sat_dn = g_.measurement.high_fraction * max_dn;
  const double gain = std::pow(10.0, g_.measurement.gain_db / 20.0);
  // Every measurement brackets from the same first exposure, not from the last one's: a sample's value
  // then depends on its pose alone, not on the order of the tour or what a restart skipped.
  double t = std::clamp(g_.measurement.initial_exposure_us, cam.exposure_min_us, cam.exposure_max_us);
  for (int b = 0; b < g_.measurement.max_brackets; ++b) {
    auto f = capture(t);
    if (!f) return f.fault();
    if (frame_sink_) frame_sink_(f.value());
    out.exposures_us.push_back(t);
    out.exposure_time_s += brdf::us_to_s(t);
    int saturated = 0;
    std::vector<double> level;
    level.reserve(roi.size());
    for (std::size_t i = 0; i < roi.size(); ++i) {
      const double dn = f->pixels[roi[i].local];
      if (dn >= sat_dn) {
        ++saturated;
        continue;
      }
      num[i] += dn - (dark_offset_[roi[i].dark] + dark_rate_[roi[i].dark] * t);
      den[i] += gain * t;
      level.push_back(dn);
    }
    double p99 = 0;
    if (!level.empty()) {
      const std::size_t q = static_cast<std::size_t>(0.99 * (level.size() - 1));
      std::nth_element(level.begin(), level.begin() + q, level.end());
      p99 = level[q];
    }
    if (saturated > kSaturatedShare * roi.size()) {
      if (t <= cam.exposure_min_us) break;
      t = std::max(cam.exposure_min_us, t / 4);
      continue;
    }
    if (p99 < g_.measurement.low_fraction * max_dn) {
      if (t >= cam.exposure_max_us) {
        out.underexposed = true;
        break;
      }
      const double dark_level = dark_offset_[roi[0].dark];
      const double factor = std::clamp((kTargetFraction * max_dn - dark_level) / std::max(p99 - dark_level, 1.0), 2.0, 16.0);
      t = std::min(cam.exposure_max_us, t * factor);
      continue;
    }
    break;  // well exposed
  }
  return {};
}

hw::Result<ChannelSignal> Measurer::measure(const AxisValues& axes) {
  if (!has_dark()) return hw::Fault{hw::FaultKind::not_ready, "measurement", "no dark frames yet"};
  const CameraPose pose = camera_pose(g_.camera, k_.forward(axes).camera);
  const Region r = roi_region(g_.camera, g_.sample, pose, 2);
  if (!(r == region_)) {
    if (auto s = camera_.set_region(r); !s) return s.fault();
    region_ = r;
  }
  const std::vector<RoiPixel> roi = roi_pixels(r, pose);  // from the read-back pose
  if (roi.empty()) return hw::Fault{hw::FaultKind::failed, "measurement", "the region of interest images on no pixel"};
  const std::size_t outside = dark_offset_.size() - 1;
  if (const auto k = std::count_if(roi.begin(), roi.end(), [&](const RoiPixel& p) { return p.dark == outside; }))
    spdlog::warn("measurement: {} pixel(s) of the region of interest lie outside the dark frames' window ({}, {}, {} x {}): "
                 "their dark level is the window's mean",
                 k, dark_window_.x, dark_window_.y, dark_window_.width, dark_window_.height);
  std::vector<double> num(roi.size(), 0), den(roi.size(), 0);
  ChannelSignal out;
  if (auto s = bracket(roi, num, den, out); !s) return s.fault();
  // Per-channel mean and standard error over the ROI.
  std::array<double, 3> sum{}, sum2{};
  std::array<int, 3> count{};
  for (std::size_t i = 0; i < roi.size(); ++i) {
    if (den[i] <= 0) {
      ++out.saturated_excluded;
      continue;
    }
    const double s = num[i] / den[i];
    const int c0 = roi[i].channel < 0 ? 0 : roi[i].channel, c1 = roi[i].channel < 0 ? 2 : roi[i].channel;
    for (int c = c0; c <= c1; ++c) {
      sum[c] += s;
      sum2[c] += s * s;
      ++count[c];
    }
  }
  for (int c = 0; c < 3; ++c) {
    if (count[c] < 2) return hw::Fault{hw::FaultKind::failed, "measurement", "too few usable ROI pixels in a channel"};
    const double m = sum[c] / count[c];
    const double var = std::max(0.0, sum2[c] / count[c] - m * m) * count[c] / (count[c] - 1);
    out.mean[c] = m;
    out.sigma[c] = std::sqrt(var / count[c]);
    out.pixels[c] = count[c];
  }
  return out;
}

hw::Result<Calibration> calibrate(const ChannelSignal& tile, const TileConfig& t, double light_zenith_rad,
                                  double view_zenith_rad) {
  Calibration c;
  const double ci = std::cos(light_zenith_rad);
  for (int ch = 0; ch < 3; ++ch) {
    const double denom = t.brdf(ch, view_zenith_rad) * ci;
    c.k[ch] = tile.mean[ch] / denom;
    c.k_sigma[ch] = tile.sigma[ch] / denom;
  }
  c.light_zenith_deg = brdf::rad_to_deg(light_zenith_rad);
  c.camera_zenith_deg = brdf::rad_to_deg(view_zenith_rad);
  if (auto s = check_calibration(c, tile); !s) return s.fault();
  return c;
}

hw::Status check_calibration(const Calibration& c, const ChannelSignal& tile) {
  static constexpr const char* kChannel[3] = {"R", "G", "B"};
  char gains[160];
  std::snprintf(gains, sizeof gains, "white-tile gain K = [%.4g, %.4g, %.4g] DN/us", c.k[0], c.k[1], c.k[2]);
  const auto refuse = [&](const std::string& why) {
    return hw::Fault{hw::FaultKind::failed, "calibration",
                     std::string(gains) + ": " + why +
                         "; nothing is scanned on it (check the light, /white_tile in_position and the dark frames)"};
  };
  for (int ch = 0; ch < 3; ++ch) {
    if (!std::isfinite(c.k[ch]) || !std::isfinite(c.k_sigma[ch]))
      return refuse(std::string("channel ") + kChannel[ch] + " is not finite");
    if (!(c.k[ch] > 0)) return refuse(std::string("channel ") + kChannel[ch] + " is not above 0 (no light on the tile)");
    if (c.k_sigma[ch] > kMaxCalibrationRelSigma * c.k[ch]) {
      char why[120];
      std::snprintf(why, sizeof why, "channel %s is uncertain by %.3g %% (at most %.3g %%)", kChannel[ch],
                    100 * c.k_sigma[ch] / c.k[ch], 100 * kMaxCalibrationRelSigma);
      return refuse(why);
    }
  }
  if (tile.underexposed) return refuse("the tile stays underexposed at the longest exposure");
  const auto [lo, hi] = std::minmax({c.k[0], c.k[1], c.k[2]});
  if (hi > kMaxCalibrationChannelRatio * lo) {
    char why[120];
    std::snprintf(why, sizeof why, "its channels differ %.3g-fold (at most %.3g-fold for a white tile)", hi / lo,
                  kMaxCalibrationChannelRatio);
    return refuse(why);
  }
  return {};
}

Reflectance to_reflectance(const ChannelSignal& s, const Calibration& c, double light_zenith_rad) {
  Reflectance r;
  const double ci = std::cos(light_zenith_rad);
  for (int ch = 0; ch < 3; ++ch) {
    r.f[ch] = std::max(0.0, s.mean[ch] / (c.k[ch] * ci));
    const double rel_s = s.mean[ch] != 0 ? s.sigma[ch] / std::abs(s.mean[ch]) : 1.0;
    const double rel_k = c.k_sigma[ch] / c.k[ch];
    r.sigma[ch] = std::max(std::abs(s.mean[ch] / (c.k[ch] * ci)), 1e-12) * std::sqrt(rel_s * rel_s + rel_k * rel_k);
  }
  return r;
}

}  // namespace gantry::daemon
