#include "gantry/hw/count_scale.h"

#include <cmath>
#include <limits>

namespace gantry::hw {

std::optional<std::int32_t> CountScale::to_counts(double units) const {
  const double c = std::round(to_counts_exact(units));
  if (!std::isfinite(c) || c < std::numeric_limits<std::int32_t>::min() || c > std::numeric_limits<std::int32_t>::max())
    return std::nullopt;
  return static_cast<std::int32_t>(c);
}

}  // namespace gantry::hw
