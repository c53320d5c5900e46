#pragma once
// What a scan's figures mean, in words (report.json "reading", the client's summary): the mapped RMSE
// against the budget's expectation for the same n (scan_budget.h), against the floor of the model on
// this material (the error of its projection onto every component: what no set of samples beats),
// and the rendering error in grey levels with what a person sees at that size.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace gantry::daemon {

// The budget's expectation for one n.
struct ExpectedError {
  double mean = 0, se = 0;  // mapped RMSE over the budget's materials, and its standard error
  std::string over;         // which materials ("12 analytic materials", "12 materials of DIR")
};

struct ScanFigures {
  int n = 0;
  double mapped_rmse = 0;
  double floor_mapped_rmse = 0;          // the projection's
  double rendering_mean_levels = 0, rendering_max_levels = 0, floor_mean_levels = 0;  // of 255, at the report's size
};

// {"expected_mapped_rmse", "expected_se", "expected_over", "ratio" (when expected), "text"}.
nlohmann::json scan_reading(const ScanFigures& f, const std::optional<ExpectedError>& expected);
// What a mean difference of `levels` grey levels (of 255) between two renderings looks like.
const char* rendering_words(double mean_levels);

}  // namespace gantry::daemon
