#include "brdf/median.h"

#include <algorithm>
#include <cassert>

namespace brdf {

float median_inplace(float* v, std::size_t n) {
  assert(n > 0);
  const std::size_t mid = n / 2;
  std::nth_element(v, v + mid, v + n);
  const float upper = v[mid];
  if (n % 2 == 1) return upper;
  const float lower = *std::max_element(v, v + mid);  // nth_element leaves the smaller half in front
  return static_cast<float>((static_cast<double>(lower) + upper) / 2.0);
}

}  // namespace brdf
