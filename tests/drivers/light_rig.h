#pragma once
// The serial light driver against the emulated controller on a pty pair.
#include <memory>

#include "drivers/config/light_config.h"
#include "drivers/serial_light.h"
#include "peer_rig.h"
#include "sim/peers/light_peer.h"
#include "sim/peers/pty_pair.h"
#include "sim/sim_light.h"

namespace test {

struct LightRig {
  SimRig sim;
  gantry::sim::peers::TempDir dir{"gantry-light"};
  gantry::sim::peers::PtyPair pty{dir.path(), "light"};
  std::shared_ptr<gantry::sim::SimLight> lamp = std::make_shared<gantry::sim::SimLight>(sim.world, sim.config.light);
  gantry::sim::peers::LightPeer peer{pty.peer().string(), lamp};
  std::unique_ptr<gantry::hw::Light> light;
  LightRig() {
    peer.start();
    const nlohmann::json p = {{"type", "serial-light"},
                              {"serial", {{"device", pty.device().string()}, {"backend", "termios"}}},
                              {"protocol", "lights/led-controller.json"},
                              {"reply_timeout_s", 0.3}};
    const auto c = gantry::drivers::config::parse_serial_light(gantry::ConfigNode(p, "test.json", "/light/backend"), config_dir());
    light = gantry::drivers::make_serial_light(c.options, c.protocol, sim.clock());
  }
};

}  // namespace test
