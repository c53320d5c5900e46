#pragma once
// What every backend factory sees while the devices of one config are built (backends.cpp).
#include <deque>
#include <filesystem>
#include <map>
#include <memory>

#include "gantry/config.h"
#include "gantryd/engine/backends.h"

namespace gantry::drivers {
class GrblController;
}

namespace gantry::daemon {

struct BackendContext {
  const GantryConfig& config;
  BackendOptions& options;
  std::shared_ptr<sim::peers::PeerSet> peers;  // when /simulation/peers serves the gantry
  std::shared_ptr<sim::SimWorld> world;        // the in-process simulation ("sim" backends) or the peers'
  std::shared_ptr<hw::Clock> clock;            // the clock drivers wait on
  std::map<std::string, std::shared_ptr<drivers::GrblController>> grbl;  // by /controllers name
  std::deque<nlohmann::json> resolved;         // backend parameters with "${peer}" resolved

  std::filesystem::path config_dir() const { return std::filesystem::path(config.file).parent_path(); }
  // The in-process simulated world, made on first use.
  sim::SimWorld& sim_world();
  // A device's backend parameters ("${peer}" replaced by its peer's endpoint), rooted at their pointer.
  ConfigNode params(const BackendConfig& b, const std::string& device);
};

// The factories of the backend table, one file each (backends/*.cpp).
std::unique_ptr<hw::Axis> make_sim_axis(BackendContext& c, const AxisConfig& a);
std::unique_ptr<hw::Camera> make_sim_camera(BackendContext& c, const CameraConfig& cam);
std::unique_ptr<hw::Light> make_sim_light(BackendContext& c, const LightConfig& l);
std::unique_ptr<hw::Axis> make_modbus_axis(BackendContext& c, const AxisConfig& a);
std::unique_ptr<hw::Axis> make_grbl_axis(BackendContext& c, const AxisConfig& a);
std::unique_ptr<hw::Light> make_serial_light(BackendContext& c, const LightConfig& l);
std::unique_ptr<hw::Camera> make_aravis_camera(BackendContext& c, const CameraConfig& cam);

}  // namespace gantry::daemon
