#include "gantryd/engine/scan_reading.h"

#include <cstdio>

namespace gantry::daemon {

const char* rendering_words(double mean_levels) {
  // Thresholds for 8-bit renderings viewed side by side: below a level the images match to the eye;
  // a few levels show at the highlight only, where the values are large.
  if (mean_levels < 1) return "indistinguishable side by side";
  if (mean_levels < 3) return "hard to tell apart but for the highlight";
  if (mean_levels < 8) return "visibly different in places";
  return "plainly different";
}

nlohmann::json scan_reading(const ScanFigures& f, const std::optional<ExpectedError>& expected) {
  nlohmann::json j;
  std::string text;
  char b[400];
  std::snprintf(b, sizeof b, "mapped RMSE %.4f at n = %d", f.mapped_rmse, f.n);
  text = b;
  if (expected && expected->mean > 0) {
    const double ratio = f.mapped_rmse / expected->mean;
    j["expected_mapped_rmse"] = expected->mean;
    j["expected_se"] = expected->se;
    j["expected_over"] = expected->over;
    j["ratio"] = ratio;
    // Within 25 % (or two standard errors) of the mean: what the budget promised for this n.
    const bool as_expected = ratio <= 1.25 || f.mapped_rmse <= expected->mean + 2 * expected->se;
    if (as_expected) std::snprintf(b, sizeof b, ": about the budget's %.4f +- %.4f for this n over %s", expected->mean, expected->se, expected->over.c_str());
    else std::snprintf(b, sizeof b, ": %.1f times the budget's %.4f +- %.4f for this n over %s, a material harder than those", ratio, expected->mean,
                       expected->se, expected->over.c_str());
    text += b;
  }
  if (f.floor_mapped_rmse > 0) {
    // The projection's error is the part no samples remove; the rest is the samples' (more of them,
    // or better placed, lower it).
    const bool model = f.floor_mapped_rmse >= 0.6 * f.mapped_rmse;
    std::snprintf(b, sizeof b, "; the model's own projection of this material is off by %.4f, so %s", f.floor_mapped_rmse,
                  model ? "most of the error is the model's, not the samples' (more samples would not remove it)"
                        : "most of the error is the samples' (more samples would lower it)");
    text += b;
  }
  std::snprintf(b, sizeof b, ". A rendering differs from the truth's by %.1f of 255 grey levels on average (%.0f at most; the "
                "projection's %.1f): %s.", f.rendering_mean_levels, f.rendering_max_levels, f.floor_mean_levels,
                rendering_words(f.rendering_mean_levels));
  text += b;
  j["text"] = text;
  return j;
}

}  // namespace gantry::daemon
