#pragma once
// The soft / specular split of Nielsen et al. 2015, Sec. 8: "determining if a material is specular is
// easily done by inspecting the magnitude of the ratio between an in-peak sample and an out-of-peak
// sample". Our rule, applied per material (all three channels stay together):
//   ratio = mean_c f_r,c(in_peak) / mean_c f_r,c(out_of_peak)
//   in_peak     = (theta_h, theta_d, phi_d) = (0, 20, 90) deg   (the mirror direction at 20 deg incidence)
//   out_of_peak = (45, 20, 90) deg                              (45 deg off the half vector)
//   specular  <=>  ratio > threshold (default 10; see docs/model.md for the MERL distribution).
// The same two directions are what a scan can measure to choose a model at reconstruction time.
#include "brdf/material.h"

namespace brdf {

// A split threshold's bounds (training option and model metadata): a peak ratio is positive and a
// threshold above 1e12 would make every material soft.
inline constexpr double kMinSplitThreshold = 1e-9, kMaxSplitThreshold = 1e12;

struct SoftSpecularRule {
  HalfDiff in_peak;
  HalfDiff out_of_peak;
  double threshold = 10.0;

  static SoftSpecularRule paper_default();
  double ratio(const Rgb& in_peak_fr, const Rgb& out_of_peak_fr) const;
  double ratio(const Material& m) const;
  bool is_specular(double r) const { return r > threshold; }
};

}  // namespace brdf
