#include "gantry/pose_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "base/units.h"
#include "gantry/motion.h"

namespace gantry {
namespace {

constexpr double kTurn = 2 * std::numbers::pi;

ArmDirections rotated(const ArmDirections& a, double psi) {
  return {rotate_about_normal(a.light, psi), rotate_about_normal(a.camera, psi)};
}

// Work bounds of the tour search (cost evaluations): the cheap phase is O(n) per evaluation, the exact
// one O(n c^2) for c candidates per direction. n = 20 stays far inside both; n = 200 plans in seconds.
constexpr long kCheapEvaluations = 2'000'000;
constexpr long kExactEvaluations = 6'000;

// Pairwise candidate move times between consecutive layers, computed on demand and cached.
class MoveTable {
 public:
  MoveTable(const GantryConfig& g, const AxisValues& start, const std::vector<std::vector<PoseCandidate>>& layers)
      : g_(g), start_(start), layers_(layers), n_(layers.size()), cache_(n_ * n_),
        cheapest_(n_ * n_, std::numeric_limits<double>::quiet_NaN()), from_start_(n_),
        clear_((n_ + 1) * (n_ + 1)) {
    for (std::size_t a = 0; a < n_; ++a)
      for (const auto& c : layers[a]) from_start_[a].push_back(move_time_s(g, start, c.axes));
    to_start_ = from_start_;
  }
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  std::vector<double>& between(std::size_t a, std::size_t b) {
    auto& m = cache_[a * n_ + b];
    if (m.empty()) {
      const auto& la = layers_[a];
      const auto& lb = layers_[b];
      m.resize(la.size() * lb.size());
      for (std::size_t i = 0; i < la.size(); ++i)
        for (std::size_t j = 0; j < lb.size(); ++j) m[i * lb.size() + j] = move_time_s(g_, la[i].axes, lb[j].axes);
    }
    return m;
  }
  double cheapest(std::size_t a, std::size_t b) {
    double& c = cheapest_[a * n_ + b];
    if (std::isnan(c)) {
      const auto& m = between(a, b);
      c = *std::min_element(m.begin(), m.end());
    }
    return c;
  }
  double cheapest_start(std::size_t a) const { return *std::min_element(from_start_[a].begin(), from_start_[a].end()); }

  // Checks the paths of the moves an order's least-time choice makes. At the first transition with a
  // failing path, every candidate pair of that transition is checked and the failing ones struck out
  // (infinite time); then the choice is made again, until every chosen move is clear. Returns the
  // exact time, infinite if no clear choice exists. A path once checked is not checked again.
  double repair(std::span<const int> order, const Constraints& c, double margin_rad, std::vector<int>* choice) {
    std::vector<int> pick;
    const std::size_t n = order.size();
    for (std::size_t round = 0; round <= 2 * n + 2; ++round) {
      const double t = tour(order, &pick);
      if (!std::isfinite(t)) return t;
      bool clear = true;
      for (std::size_t s = 0; s <= n && clear; ++s) {
        const std::size_t a = s == 0 ? kStart : static_cast<std::size_t>(order[s - 1]);
        const std::size_t b = s < n ? static_cast<std::size_t>(order[s]) : kStart;
        const std::size_t i = s == 0 ? 0 : static_cast<std::size_t>(pick[s - 1]);
        const std::size_t j = s < n ? static_cast<std::size_t>(pick[s]) : 0;
        if (path_clear(a, b, i, j, c, margin_rad)) continue;
        clear = false;
        const std::size_t na = a == kStart ? 1 : layers_[a].size(), nb = b == kStart ? 1 : layers_[b].size();
        for (std::size_t x = 0; x < na; ++x)
          for (std::size_t y = 0; y < nb; ++y) path_clear(a, b, x, y, c, margin_rad);
      }
      if (clear) {
        if (choice) *choice = pick;
        return t;
      }
    }
    return kNever;
  }

  // Exact time of an order (shortest path through the layers), with the picks.
  double tour(std::span<const int> order, std::vector<int>* choice) {
    if (order.empty()) return 0;
    std::vector<std::vector<double>> cost(order.size());
    std::vector<std::vector<int>> back(order.size());
    cost[0] = from_start_[order[0]];
    for (std::size_t s = 1; s < order.size(); ++s) {
      const auto& m = between(order[s - 1], order[s]);
      const std::size_t na = layers_[order[s - 1]].size(), nb = layers_[order[s]].size();
      cost[s].assign(nb, std::numeric_limits<double>::infinity());
      back[s].assign(nb, 0);
      for (std::size_t i = 0; i < na; ++i)
        for (std::size_t j = 0; j < nb; ++j) {
          const double c = cost[s - 1][i] + m[i * nb + j];
          if (c < cost[s][j]) {
            cost[s][j] = c;
            back[s][j] = static_cast<int>(i);
          }
        }
    }
    const std::size_t last = order.size() - 1;
    double best = std::numeric_limits<double>::infinity();
    int pick = 0;
    for (std::size_t j = 0; j < cost[last].size(); ++j) {
      const double c = cost[last][j] + to_start_[order[last]][j];
      if (c < best) {
        best = c;
        pick = static_cast<int>(j);
      }
    }
    if (choice) {
      choice->assign(order.size(), 0);
      for (std::size_t s = last + 1; s-- > 0;) {
        (*choice)[s] = pick;
        if (s > 0) pick = back[s][pick];
      }
    }
    return best;
  }

 private:
  static constexpr std::size_t kStart = static_cast<std::size_t>(-1);  // the start pose, as a layer of one

  // Time of the move from candidate i of layer a to candidate j of layer b, as the table holds it.
  double& time_of(std::size_t a, std::size_t b, std::size_t i, std::size_t j) {
    if (a == kStart) return from_start_[b][j];
    if (b == kStart) return to_start_[a][i];
    return between(a, b)[i * layers_[b].size() + j];
  }
  const AxisValues& axes_of(std::size_t layer, std::size_t i) const {
    return layer == kStart ? start_ : layers_[layer][i].axes;
  }
  // Whether the path of that move is clear; a blocked one is struck out of the table (infinite time).
  bool path_clear(std::size_t a, std::size_t b, std::size_t i, std::size_t j, const Constraints& c, double margin_rad) {
    double& t = time_of(a, b, i, j);
    if (!std::isfinite(t)) return false;
    const std::size_t ca = a == kStart ? n_ : a, cb = b == kStart ? n_ : b;
    const std::size_t nb = b == kStart ? 1 : layers_[b].size();
    auto& known = clear_[ca * (n_ + 1) + cb];
    if (known.empty()) known.assign((a == kStart ? 1 : layers_[a].size()) * nb, 0);
    std::uint8_t& k = known[i * nb + j];
    if (k) return true;
    if (!c.check_path(axes_of(a, i), axes_of(b, j), 16, margin_rad)) {
      t = kNever;
      return false;
    }
    k = 1;
    return true;
  }

  const GantryConfig& g_;
  const AxisValues& start_;
  const std::vector<std::vector<PoseCandidate>>& layers_;
  std::size_t n_;
  std::vector<std::vector<double>> cache_;
  std::vector<double> cheapest_;  // the least time of each pair of layers, NaN until asked for
  std::vector<std::vector<double>> from_start_, to_start_;
  std::vector<std::vector<std::uint8_t>> clear_;  // by layer pair (the start as layer n): 1 = path checked, clear
};

// Improves an open path start -> order -> start by 2-opt reversals and or-opt moves of 1..3 nodes
// until no move helps, `max_passes` passes or `max_evaluations` calls of `cost` (the time of a whole
// order): a bound on the work, not on the clock, so that the same input gives the same plan.
template <class Cost>
void improve(std::vector<int>& order, Cost&& cost, int max_passes, long max_evaluations) {
  long evaluations = 0;
  auto counted = [&](const std::vector<int>& o) {
    ++evaluations;
    return cost(o);
  };
  double best = counted(order);
  for (int pass = 0; pass < max_passes && evaluations < max_evaluations; ++pass) {
    bool better = false;
    const int n = static_cast<int>(order.size());
    for (int i = 0; i + 1 < n && evaluations < max_evaluations; ++i)
      for (int j = i + 1; j < n; ++j) {
        std::vector<int> t = order;
        std::reverse(t.begin() + i, t.begin() + j + 1);
        const double c = counted(t);
        if (c < best - 1e-9) {
          best = c;
          order = std::move(t);
          better = true;
        }
      }
    for (int len = 1; len <= 3 && evaluations < max_evaluations; ++len)
      for (int i = 0; i + len <= n && evaluations < max_evaluations; ++i)
        for (int j = 0; j + len <= n; ++j) {
          if (j == i) continue;
          std::vector<int> t = order;
          std::vector<int> seg(t.begin() + i, t.begin() + i + len);
          t.erase(t.begin() + i, t.begin() + i + len);
          t.insert(t.begin() + std::min<int>(j, static_cast<int>(t.size())), seg.begin(), seg.end());
          const double c = counted(t);
          if (c < best - 1e-9) {
            best = c;
            order = std::move(t);
            better = true;
          }
        }
    if (!better) break;
  }
}

}  // namespace

PosePlanner::PosePlanner(const Constraints& c, const PlanOptions& o) : c_(&c), o_(o), base_(c.kinematics().home()) {
  const GantryConfig& g = c.kinematics().config();
  base_[g.axis_index(g.tile.axis)] = g.tile.out_position;
}

template <class Visit>
bool PosePlanner::for_each_pose(const ArmDirections& a0, bool swapped, bool allow_rotation, Visit&& visit) const {
  const Kinematics& k = c_->kinematics();
  const GantryConfig& g = k.config();
  const ArmDirections a = swapped ? ArmDirections{a0.camera, a0.light} : a0;
  if (!c_->check_directions(a) || !c_->check_full_circle_zones(a)) return false;
  const std::vector<double> psis =
      allow_rotation ? k.geometry().isotropic_rotations_rad(a, o_.rotation_samples) : std::vector<double>{0.0};
  const auto roles = k.geometry().roles();
  const auto& joint_axes = k.joint_axes();
  for (const double psi : psis) {
    const ArmDirections r = rotated(a, psi);
    // Zones depend on the arm directions alone: a rotation that puts an arm in one is not solved for
    // (check_axes below stays the authority on every pose).
    if (!c_->check_zones(r)) continue;
    for (const Joints& q : k.geometry().inverse(r)) {
      // Every combination of whole turns on the periodic joints that stays within the soft limits.
      std::vector<std::vector<double>> values(roles.size());
      bool empty = false;
      for (std::size_t j = 0; j < roles.size(); ++j) {
        const AxisConfig& ax = g.axes[joint_axes[j]];
        for (int turn = roles[j].periodic ? -2 : 0; turn <= (roles[j].periodic ? 2 : 0); ++turn) {
          const double v = (q[j] + turn * kTurn) * brdf::kDegPerRad;
          if (v >= ax.min - 1e-9 && v <= ax.max + 1e-9) values[j].push_back(v);
        }
        empty = empty || values[j].empty();
      }
      if (empty) continue;
      std::vector<std::size_t> idx(roles.size(), 0);
      while (true) {
        AxisValues axes = base_;
        for (std::size_t j = 0; j < roles.size(); ++j) axes[joint_axes[j]] = values[j][idx[j]];
        if (c_->check_axes(axes)) {
          if (visit(PoseCandidate{axes, r, swapped, psi})) return true;
        }
        std::size_t j = 0;
        while (j < roles.size() && ++idx[j] == values[j].size()) idx[j++] = 0;
        if (j == roles.size()) break;
      }
    }
  }
  return false;
}

std::vector<PoseCandidate> PosePlanner::candidates(const brdf::HalfDiff& d, std::string* reason) const {
  const brdf::LightView lv = brdf::to_light_view(d, 0.0);
  const ArmDirections a{lv.light, lv.view};
  std::vector<PoseCandidate> out;
  for (const bool swapped : {false, true})
    for_each_pose(a, swapped, true, [&](PoseCandidate&& c) {
      out.push_back(std::move(c));
      return false;
    });
  if (out.empty() && reason) {
    const Check c = c_->check_directions(a);
    *reason = c ? "no pose of the " + std::string(c_->kinematics().geometry().name()) +
                      " geometry reaches it within the soft limits and forbidden zones"
                : c.reason;
  }
  return out;
}

bool PosePlanner::reachable(const brdf::HalfDiff& d) const {
  const brdf::LightView lv = brdf::to_light_view(d, 0.0);
  const ArmDirections a{lv.light, lv.view};
  for (const bool swapped : {false, true})
    if (for_each_pose(a, swapped, true, [](PoseCandidate&&) { return true; })) return true;
  return false;
}

std::vector<PoseCandidate> PosePlanner::candidates_for(const ArmDirections& a, bool allow_rotation) const {
  std::vector<PoseCandidate> out;
  for_each_pose(a, false, allow_rotation, [&](PoseCandidate&& c) {
    out.push_back(std::move(c));
    return false;
  });
  return out;
}

double tour_time_s(const GantryConfig& config, const AxisValues& start,
                   const std::vector<std::vector<PoseCandidate>>& layers, std::span<const int> order,
                   std::vector<int>* choice) {
  MoveTable t(config, start, layers);
  return t.tour(order, choice);
}

Plan PosePlanner::plan(std::span<const brdf::HalfDiff> directions, const AxisValues& start) const {
  const GantryConfig& g = c_->kinematics().config();
  Plan plan;
  std::vector<std::vector<PoseCandidate>> layers;
  std::vector<int> input_index;
  for (std::size_t i = 0; i < directions.size(); ++i) {
    std::string reason;
    auto c = candidates(directions[i], &reason);
    if (c.empty()) {
      plan.unreachable.push_back({static_cast<int>(i), directions[i], reason});
      continue;
    }
    if (const Check r = c_->check_resolution(directions[i]); !r)
      plan.unresolved.push_back({static_cast<int>(i), directions[i], r.reason});
    layers.push_back(std::move(c));
    input_index.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(layers.size());
  if (n == 0) return plan;
  MoveTable table(g, start, layers);

  // Nearest neighbour on the cheapest candidate-to-candidate times, from the start pose, improved by
  // 2-opt / or-opt on those times, then polished with the exact layered cost.
  std::vector<int> order;
  std::vector<bool> used(n, false);
  for (int step = 0; step < n; ++step) {
    int best = -1;
    double best_t = std::numeric_limits<double>::infinity();
    for (int b = 0; b < n; ++b) {
      if (used[b]) continue;
      const double t = order.empty() ? table.cheapest_start(b) : table.cheapest(order.back(), b);
      if (t < best_t) {
        best_t = t;
        best = b;
      }
    }
    used[best] = true;
    order.push_back(best);
  }
  improve(order, [&](const std::vector<int>& o) {
    double t = table.cheapest_start(o.front()) + table.cheapest_start(o.back());
    for (std::size_t s = 1; s < o.size(); ++s) t += table.cheapest(o[s - 1], o[s]);
    return t;
  }, 50, kCheapEvaluations);
  improve(order, [&](const std::vector<int>& o) { return table.tour(o, nullptr); }, o_.exact_passes, kExactEvaluations);

  const double exposure = o_.exposure_s_per_pose * n;
  std::vector<int> choice;
  double tour = table.repair(order, *c_, o_.path_margin_rad, &choice);
  if (!std::isfinite(tour)) {
    // This order has no clear choice of poses: search orders again on the path-checked cost.
    improve(order, [&](const std::vector<int>& o) { return table.repair(o, *c_, o_.path_margin_rad, nullptr); }, 2,
            kExactEvaluations / 4);
    tour = table.repair(order, *c_, o_.path_margin_rad, &choice);
  }
  if (!std::isfinite(tour)) {
    // No choice of poses in this order keeps every path clear: report the directions instead.
    for (int i : input_index) plan.unreachable.push_back({i, directions[i], "no collision-free path between the poses"});
    return plan;
  }
  plan.planned_time_s = tour + exposure;
  AxisValues prev = start;
  std::vector<const PoseCandidate*> picked(n);
  for (int s = 0; s < n; ++s) {
    const PoseCandidate& c = layers[order[s]][choice[s]];
    picked[order[s]] = &c;
    plan.poses.push_back({input_index[order[s]], directions[input_index[order[s]]], c, move_time_s(g, prev, c.axes)});
    prev = c.axes;
  }
  // The same poses in the order given.
  prev = start;
  plan.table_order_time_s = exposure;
  for (int i = 0; i < n; ++i) {
    plan.table_order_time_s += move_time_s(g, prev, picked[i]->axes);
    prev = picked[i]->axes;
  }
  plan.table_order_time_s += move_time_s(g, prev, start);
  return plan;
}

}  // namespace gantry
