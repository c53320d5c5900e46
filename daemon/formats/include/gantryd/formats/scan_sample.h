#pragma once
// A measured sample as the scanner hands it on and journal.jsonl and report.json hold it: the signal
// (DN per microsecond at unit gain), the calibrated reflectance (1/sr) and where it was measured.
#include <array>
#include <vector>

#include "brdf/rusinkiewicz.h"
#include "gantry/kinematics.h"

namespace gantry::daemon {

struct ChannelSignal {
  std::array<double, 3> mean{};    // DN/us at 0 dB, dark subtracted
  std::array<double, 3> sigma{};   // standard error of the mean
  std::array<int, 3> pixels{};     // ROI pixels used per channel
  std::vector<double> exposures_us;
  double exposure_time_s = 0;
  int saturated_excluded = 0;      // ROI pixels saturated in every bracket
  bool underexposed = false;       // still below low_fraction at the longest exposure
};

struct Reflectance {
  std::array<double, 3> f{};
  std::array<double, 3> sigma{};
};

struct ScanSample {
  int index = 0;                 // the direction's position in the plan's input
  brdf::HalfDiff planned;
  brdf::HalfDiff measured;       // from the read-back axes
  AxisValues planned_axes, read_back;
  bool swapped = false;
  Reflectance value;
  ChannelSignal signal;
  double move_time_s = 0;
  int attempt = 1;               // 2: measured once more after the scan (ScanHooks::remeasure)
};

}  // namespace gantry::daemon
