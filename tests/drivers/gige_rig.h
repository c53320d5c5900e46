#pragma once
// The Aravis camera driver against the in-process GigE Vision peer fed by the simulated sensor.
#include <memory>

#include "drivers/aravis_camera.h"
#include "drivers/config/aravis_config.h"
#include "peer_rig.h"
#include "sim/peers/gige_camera_peer.h"
#include "sim/sim_camera.h"

namespace test {

inline std::unique_ptr<gantry::hw::Camera> aravis(const nlohmann::json& params, std::shared_ptr<gantry::hw::Clock> clock) {
  nlohmann::json p = {{"type", "aravis"}, {"packet_size", 9000}};
  for (auto& [k, v] : params.items()) p[k] = v;
  return gantry::drivers::make_aravis_camera(
      gantry::drivers::config::parse_aravis_camera(gantry::ConfigNode(p, "test.json", "/camera/backend")), std::move(clock));
}

struct GigeRig {
  SimRig sim;
  std::shared_ptr<gantry::sim::SimCamera> sensor = std::make_shared<gantry::sim::SimCamera>(sim.world, sim.config.camera);
  gantry::sim::peers::GigeCameraPeer peer{"127.0.0.1", "SIMCAM1", sensor, sim.config.camera};
  std::unique_ptr<gantry::hw::Camera> cam;
  explicit GigeRig(const nlohmann::json& params = {{"serial", "SIMCAM1"}, {"address", "127.0.0.1"}}) {
    peer.start();
    cam = aravis(params, sim.clock());
  }
};

}  // namespace test
