#pragma once
// Shared set-up of the driver tests: the default simulated gantry on a clock that runs by itself
// (the peers serve it from their own threads), a simulated motor per axis, and the drivers built from
// backend parameters as a config would give them.
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "brdf/analytic/generator.h"
#include "gantry/config.h"
#include "sim/sim_axis.h"
#include "sim/world.h"

namespace test {

inline std::filesystem::path source_dir() { return GANTRY_SOURCE_DIR; }
inline std::filesystem::path config_dir() { return source_dir() / "config"; }

inline nlohmann::json sim_config_json(double time_scale = 0.02) {
  std::ifstream in(config_dir() / "sim.json");
  auto j = nlohmann::json::parse(in);
  j["simulation"]["time_scale"] = time_scale;
  return j;
}

// A simulated world whose devices the peers expose.
struct SimRig {
  gantry::GantryConfig config;
  std::shared_ptr<gantry::sim::SimWorld> world;
  explicit SimRig(const nlohmann::json& j = sim_config_json())
      : config(gantry::parse_gantry_config(j, "sim-test.json")),
        world(std::make_shared<gantry::sim::SimWorld>(
            config, std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(3, 7)))) {}
  std::shared_ptr<gantry::sim::SimAxis> motor(const std::string& axis) {
    return std::make_shared<gantry::sim::SimAxis>(world, config.axis(axis));
  }
  std::shared_ptr<gantry::hw::Clock> clock() { return {world, &world->clock()}; }
};

}  // namespace test
