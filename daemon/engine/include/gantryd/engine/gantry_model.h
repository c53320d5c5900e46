#pragma once
// A gantry description with its kinematics, constraints and planner, built once and kept together
// (each refers to the one before).
#include <memory>
#include <string>

#include "gantry/config.h"
#include "gantry/constraints.h"
#include "gantry/kinematics.h"
#include "gantry/pose_planner.h"

namespace gantry::daemon {

struct GantryModel {
  GantryConfig config;
  std::unique_ptr<Kinematics> kinematics;
  std::unique_ptr<Constraints> constraints;
  std::unique_ptr<PosePlanner> planner;

  explicit GantryModel(GantryConfig c)
      : config(std::move(c)),
        kinematics(std::make_unique<Kinematics>(config)),
        constraints(std::make_unique<Constraints>(*kinematics)),
        planner(std::make_unique<PosePlanner>(*constraints, PlanOptions{24, config.measurement.planning_exposure_s})) {}
  GantryModel(const GantryModel&) = delete;  // the parts point at `config`: never moved
  GantryModel& operator=(const GantryModel&) = delete;

  // Throws ConfigError naming the file, the pointer, the value and the bound.
  static GantryModel load(const std::string& path) { return GantryModel(load_gantry_config(path)); }
};

}  // namespace gantry::daemon
