#pragma once
// Shared helpers of the gantry tests: the default simulated gantry's description, editable.
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "gantry/config.h"
#include "gantry/constraints.h"
#include "gantry/kinematics.h"
#include "gantry/pose_planner.h"

namespace test {

inline std::filesystem::path sim_config_path() { return std::filesystem::path(GANTRY_SOURCE_DIR) / "config" / "sim.json"; }

inline nlohmann::json sim_json() {
  std::ifstream in(sim_config_path());
  return nlohmann::json::parse(in);
}

// A parsed gantry with its kinematics, constraints and planner, kept together (they refer to each other).
struct Rig {
  gantry::GantryConfig config;
  std::unique_ptr<gantry::Kinematics> kin;
  std::unique_ptr<gantry::Constraints> constraints;
  std::unique_ptr<gantry::PosePlanner> planner;
  explicit Rig(const nlohmann::json& j, int rotations = 24)
      : config(gantry::parse_gantry_config(j, "test.json")),
        kin(std::make_unique<gantry::Kinematics>(config)),
        constraints(std::make_unique<gantry::Constraints>(*kin)),
        planner(std::make_unique<gantry::PosePlanner>(*constraints,
                                                      gantry::PlanOptions{rotations, config.measurement.planning_exposure_s})) {}
};

// The config error message of parsing j (empty if it parses).
inline std::string config_error(const nlohmann::json& j) {
  try {
    gantry::parse_gantry_config(j, "test.json");
  } catch (const gantry::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace test
