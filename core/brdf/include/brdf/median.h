#pragma once
// Exact median by selection (std::nth_element, O(n)), reordering the input.
// Even count: the mean of the two middle values (as numpy.median). n must be > 0.
#include <cstddef>

namespace brdf {

float median_inplace(float* values, std::size_t n);

}  // namespace brdf
