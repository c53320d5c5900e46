#pragma once
// Published and baseline direction sets, in Rusinkiewicz angles (radians).
#include <cstdint>
#include <vector>

#include "brdf/rusinkiewicz.h"

namespace brdf {

// Nielsen et al. 2015, Table 1 (point sampling), for n in {1, 2, 5, 10, 20}; empty for other n.
std::vector<HalfDiff> table1_directions(int n);
// Table 2 (images of a sphere): theta_d of each slice, n in {1, 2, 5}.
std::vector<double> table2_theta_d_rad(int n);

// Westlund and Meyer 2001 (the paper's Fig. 8): light at 45 deg incidence, view in the plane of
// incidence at the aspecular angles 15, 25, 45, 75, 110 deg, measured from the mirror direction towards
// the light. n = 5 only.
std::vector<HalfDiff> industry_directions();

}  // namespace brdf
