#pragma once
// Resolves a `--directions SET` value to model rows for a given n: table1, industry, random, optimized,
// or a DIRS.json file. Directions are snapped to their MERL cell (as the paper's evaluation does).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/directions.h"
#include "brdf/model_lookup.h"

namespace brdf {

struct DirectionDraw {
  std::vector<RowBlend> rows;
  std::vector<merl::Cell> cells;
  double condition_number = 0;
};

struct DirectionRequest {
  std::string set;       // table1 | industry | random | optimized | path
  int restarts = 50;
  int candidates = 500;
  std::uint64_t seed = 1;
  int random_draws = 20;
  const std::vector<std::uint8_t>* mask = nullptr;
  Objective objective = Objective::replay;  // optimized: replay (the project's) or condition_number (the paper's)
  RidgeSettings ridge{0, 40.0};             // optimized with replay: the reconstruction designed for
  std::function<bool()> cancelled;          // optimized: OptimizerOptions::cancelled
  std::function<void(int, int)> on_restart;  // optimized: OptimizerOptions::on_restart
};

// One or more draws (random gives random_draws) of n directions. Throws InputError when the set has no
// n-direction variant or a direction is outside the model.
std::vector<DirectionDraw> resolve_directions(const Model& model, const DirectionRequest& req, int n);

// The n a DIRS.json file holds (0 for the named sets).
int file_direction_count(const std::string& set);

}  // namespace brdf
