#pragma once
// Builds the devices a gantry description names. The one table from backend names to factories is
// daemon/engine/src/backends.cpp; only it names concrete device classes. The simulated backend ("sim") goes
// through the same path as real hardware.
#include <functional>
#include <memory>
#include <vector>

#include "brdf/material.h"
#include "gantry/config.h"
#include "gantry/geometry.h"
#include "gantry/hw/axis.h"
#include "gantry/hw/camera.h"
#include "gantry/hw/clock.h"
#include "gantry/hw/light.h"

namespace gantry::sim {
class SimWorld;
}
namespace gantry::sim::peers {
class PeerSet;
}

namespace gantry::daemon {

struct BackendOptions {
  // For "sim" devices: the material on the simulated sample (its ground truth).
  std::shared_ptr<const brdf::Material> sim_material;
  // For "sim" devices: the geometry the simulated world uses for its physics, when it should differ
  // from the configured one (tests that a miswired gantry is caught).
  std::unique_ptr<Geometry> sim_physics;
  // Wraps each axis the controller sees (tests: a unit bug between controller and drive).
  std::function<std::unique_ptr<hw::Axis>(std::unique_ptr<hw::Axis>)> wrap_axis = nullptr;
  // Build the devices to check their parameters only: protocol peers are not started (no socket,
  // pty or camera opened) and no driver connects.
  bool check_only = false;
  // A batch job (a dry run): with every device on an in-process peer, the simulation's clock skips
  // waits instead of sleeping them (sim::SimClock). Ignored otherwise.
  bool skip_sim_waits = false;
};

struct Devices {
  Devices() = default;
  Devices(Devices&&) = default;
  Devices& operator=(Devices&&) = default;
  ~Devices();  // the simulation stops following the drivers' read-back before they go
  std::shared_ptr<sim::peers::PeerSet> peers;   // the protocol peers (/simulation/peers); outlive the drivers
  std::vector<std::unique_ptr<hw::Axis>> axes;  // /axes order
  std::unique_ptr<hw::Camera> camera;
  std::unique_ptr<hw::Light> light;
  std::shared_ptr<hw::Clock> clock;
  std::shared_ptr<sim::SimWorld> sim_world;      // set when the devices are simulated (in-process or by peers)
};

// Throws ConfigError naming the backend's pointer for an unknown backend name, and when simulated
// and real devices are mixed (the simulation runs on its own clock). With /simulation/peers, starts
// the protocol peers first and builds the drivers against them (sim/peers/peer_set.h).
Devices make_devices(const GantryConfig& config, BackendOptions options);
// The backend checks of make_devices without building anything.
void check_backends(const GantryConfig& config);
// Every device's parameters checked as make_devices would, without starting or connecting anything
// (plan and reachable accept exactly the descriptions dry-run and the service accept).
void validate_devices(const GantryConfig& config);

std::vector<std::string> backend_names();

}  // namespace gantry::daemon
