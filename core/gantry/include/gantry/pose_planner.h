#pragma once
// From Rusinkiewicz directions to gantry poses and a scan order.
//
// Every direction has a family of equivalent poses: any rotation about the normal (isotropy: any
// phi_h) and light and camera swapped (reciprocity: phi_d -> phi_d + pi). candidates() lists those that
// pass every constraint; plan() orders the directions and picks one candidate each so that the total
// time from home, through every pose, back to home is least: a nearest-neighbour tour on the cheapest
// candidate-to-candidate move times, improved by 2-opt and or-opt, then polished with the exact cost
// (a shortest path through the layers of candidates for a fixed order, which also picks the poses);
// the chosen moves' paths are checked (Constraints::check_path) and failing ones replaced.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/units.h"
#include "brdf/rusinkiewicz.h"
#include "gantry/constraints.h"

namespace gantry {

struct PoseCandidate {
  AxisValues axes;
  ArmDirections arms;
  bool swapped = false;     // the light goes where the direction's view is
  double rotation_rad = 0;  // about the normal, from to_light_view(direction, 0)
};

struct PlannedPose {
  int index = 0;                // the direction's position in the input
  brdf::HalfDiff direction;
  PoseCandidate pose;
  double move_time_s = 0;       // from the previous pose
};

struct UnreachableDirection {
  int index = 0;
  brdf::HalfDiff direction;
  std::string reason;
};

struct Plan {
  std::vector<PlannedPose> poses;   // in visiting order
  std::vector<UnreachableDirection> unreachable;
  std::vector<UnreachableDirection> unresolved;  // planned, but finer than the angular resolution
  double planned_time_s = 0;        // home -> poses -> home, with settle and exposure time
  double table_order_time_s = 0;    // the same poses visited in the input order
};

struct PlanOptions {
  int rotation_samples = 24;        // rotations about the normal tried per direction (two-arm geometry)
  double exposure_s_per_pose = 0;   // added per pose to both times
  int exact_passes = 4;             // 2-opt / or-opt passes on the exact cost
  // Paths are planned this much clear of the separation and the zones, so that the controller's
  // check from the read-back positions (positioning error) passes.
  double path_margin_rad = brdf::deg_to_rad(0.1);
};

class PosePlanner {
 public:
  PosePlanner(const Constraints& c, const PlanOptions& o);

  // Every constraint-passing pose of a direction; if none, `reason` (if given) says why.
  std::vector<PoseCandidate> candidates(const brdf::HalfDiff& d, std::string* reason = nullptr) const;
  // Whether any pose reaches d (stops at the first).
  bool reachable(const brdf::HalfDiff& d) const;
  // Reachable and resolved by the angular resolution: what the reachable mask holds.
  bool measurable(const brdf::HalfDiff& d) const { return c_->check_resolution(d) && reachable(d); }
  // The poses placing light and camera along a given pair, or its rotations about the normal.
  std::vector<PoseCandidate> candidates_for(const ArmDirections& a, bool allow_rotation) const;

  Plan plan(std::span<const brdf::HalfDiff> directions, const AxisValues& start) const;

  const Constraints& constraints() const { return *c_; }

 private:
  template <class Visit>
  bool for_each_pose(const ArmDirections& a, bool swapped, bool allow_rotation, Visit&& visit) const;
  const Constraints* c_;
  PlanOptions o_;
  AxisValues base_;  // home, tile slid out: the axes a candidate does not set
};

// Total time of visiting layers of candidates in the given order from `start` back to `start`, with
// the least-time choice per layer (dynamic programming over the layers); `choice` gets the picks.
double tour_time_s(const GantryConfig& config, const AxisValues& start,
                   const std::vector<std::vector<PoseCandidate>>& layers, std::span<const int> order,
                   std::vector<int>* choice);

}  // namespace gantry
