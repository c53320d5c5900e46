#include "brdf/direction_source.h"

#include <cstdlib>
#include <filesystem>

#include "base/error.h"
#include "base/rng.h"
#include "brdf/direction_sets.h"
#include "brdf/dirs_file.h"
#include "brdf/named_sets.h"

namespace brdf {
namespace {

DirectionDraw from_directions(const Model& model, const std::vector<HalfDiff>& dirs, const std::string& what) {
  DirectionDraw d;
  std::vector<std::int32_t> rows;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const merl::Cell c = merl::lookup(dirs[i]);
    const auto b = cell_row(model, c);
    if (!b)
      throw InputError(what + ": direction " + std::to_string(i) + " falls in cell [" + std::to_string(c.theta_h) + ", " +
                       std::to_string(c.theta_d) + ", " + std::to_string(c.phi_d) + "], which the model does not hold");
    d.rows.push_back(*b);
    d.cells.push_back(c);
    rows.push_back(b->rows[0]);
  }
  d.condition_number = condition_number(model, rows, std::min<int>(static_cast<int>(rows.size()), model.components()));
  return d;
}

DirectionDraw from_rows(const Model& model, const std::vector<std::int32_t>& rows, double kappa) {
  DirectionDraw d;
  for (std::int32_t r : rows) {
    const merl::Cell c = merl::cell_of(model.cells()[static_cast<std::size_t>(r)]);
    d.rows.push_back(*cell_row(model, c));
    d.cells.push_back(c);
  }
  d.condition_number = kappa;
  return d;
}

std::vector<DirectionDraw> random_draws(const Model& model, const DirectionRequest& req, int n) {
  const auto allowed = allowed_rows(model, req.mask, n);
  std::vector<DirectionDraw> draws;
  for (int d = 0; d < req.random_draws; ++d) {
    Rng rng(req.seed * 1000003ull + static_cast<std::uint64_t>(d) * 7919ull + static_cast<std::uint64_t>(n));
    std::vector<std::int32_t> rows;
    while (static_cast<int>(rows.size()) < n) {
      const std::int32_t r = allowed[rng.below(allowed.size())];
      if (std::find(rows.begin(), rows.end(), r) == rows.end()) rows.push_back(r);
    }
    draws.push_back(from_rows(model, rows, condition_number(model, rows, std::min(n, model.components()))));
  }
  return draws;
}

DirectionDraw optimized_draw(const Model& model, const DirectionRequest& req, int n) {
  OptimizerOptions o;
  o.n = n;
  o.restarts = req.restarts;
  o.candidates = req.candidates;
  o.seed = req.seed;
  o.mask = req.mask;
  o.objective = req.objective;
  o.ridge = req.ridge;
  o.cancelled = req.cancelled;
  o.on_restart = req.on_restart;
  const DirectionSet s = optimize_directions(model, o);
  return from_rows(model, s.rows, s.condition_number);
}

std::vector<DirectionDraw> named_draws(const Model& model, const DirectionRequest& req, const NamedSetInfo& set, int n) {
  if (!set.point) throw InputError("--directions " + req.set + " is a sphere-mode set: add --mode sphere");
  if (!set_has(set, n)) throw InputError("directions " + req.set + ": the set has " + counts_text(set) + ", not " + std::to_string(n));
  switch (set.set) {
    case NamedSet::table1: return {from_directions(model, table1_directions(n), req.set)};
    case NamedSet::industry: return {from_directions(model, industry_directions(), req.set)};
    case NamedSet::random: return random_draws(model, req, n);
    case NamedSet::optimized: return {optimized_draw(model, req, n)};
    case NamedSet::table2: break;  // refused above: a sphere-mode set
  }
  std::abort();
}

}  // namespace

int file_direction_count(const std::string& set) {
  if (named_set(set)) return 0;
  const DirsFile f = read_dirs(set);
  return static_cast<int>(f.directions.size() + f.slices.size());
}

std::vector<DirectionDraw> resolve_directions(const Model& model, const DirectionRequest& req, int n) {
  if (const NamedSetInfo* set = named_set(req.set)) return named_draws(model, req, *set, n);
  if (!std::filesystem::exists(req.set))
    throw InputError("directions \"" + req.set + "\": not " + point_set_names() + ", nor an existing DIRS.json");
  const DirsFile f = read_dirs(req.set);
  if (f.mode != "point") throw InputError(req.set + ": a sphere-mode set; evaluate it with --mode sphere");
  if (static_cast<int>(f.directions.size()) != n)
    throw InputError(req.set + ": holds " + std::to_string(f.directions.size()) + " directions, asked for n = " + std::to_string(n));
  return {from_directions(model, f.directions, req.set)};
}

}  // namespace brdf
