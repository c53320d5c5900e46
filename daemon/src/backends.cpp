// The one table from backend names to device factories. A real driver (Modbus drive, GRBL controller,
// Aravis camera, serial light controller) is added here and in drivers/; docs/adding-hardware.md.
#include "gantryd/backends.h"

#include "sim/sim_axis.h"
#include "sim/sim_camera.h"
#include "sim/sim_light.h"
#include "sim/world.h"

namespace gantry::daemon {
namespace {

struct Context {
  const GantryConfig& config;
  BackendOptions& options;
  std::shared_ptr<sim::SimWorld> world;
  sim::SimWorld& sim_world() {
    if (!world) world = std::make_shared<sim::SimWorld>(config, options.sim_material, std::move(options.sim_physics));
    return *world;
  }
};

struct AxisBackend {
  const char* name;
  std::unique_ptr<hw::Axis> (*make)(Context&, const AxisConfig&);
};
struct CameraBackend {
  const char* name;
  std::unique_ptr<hw::Camera> (*make)(Context&, const CameraConfig&);
};
struct LightBackend {
  const char* name;
  std::unique_ptr<hw::Light> (*make)(Context&, const LightConfig&);
};

constexpr AxisBackend kAxisBackends[] = {
    {"sim", [](Context& c, const AxisConfig& a) -> std::unique_ptr<hw::Axis> {
       c.sim_world();
       return std::make_unique<sim::SimAxis>(c.world, a);
     }},
};
constexpr CameraBackend kCameraBackends[] = {
    {"sim", [](Context& c, const CameraConfig& cam) -> std::unique_ptr<hw::Camera> {
       c.sim_world();
       return std::make_unique<sim::SimCamera>(c.world, cam);
     }},
};
constexpr LightBackend kLightBackends[] = {
    {"sim", [](Context& c, const LightConfig& l) -> std::unique_ptr<hw::Light> {
       c.sim_world();
       return std::make_unique<sim::SimLight>(c.world, l);
     }},
};

template <class Table, class Cfg>
auto find_backend(const Table& table, const GantryConfig& g, const Cfg& cfg) {
  for (const auto& e : table)
    if (cfg.backend.type == e.name) return e.make;
  std::string known;
  for (const auto& e : table) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw ConfigError(g.file + ": " + cfg.backend.pointer + "/type = \"" + cfg.backend.type +
                    "\": unknown backend (available in this build: " + known + ")");
}

}  // namespace

std::vector<std::string> backend_names() {
  std::vector<std::string> n;
  for (const auto& e : kAxisBackends) n.push_back(std::string("axis:") + e.name);
  for (const auto& e : kCameraBackends) n.push_back(std::string("camera:") + e.name);
  for (const auto& e : kLightBackends) n.push_back(std::string("light:") + e.name);
  return n;
}

Devices make_devices(const GantryConfig& g, BackendOptions options) {
  for (const auto& a : g.axes) find_backend(kAxisBackends, g, a);
  find_backend(kCameraBackends, g, g.camera);
  find_backend(kLightBackends, g, g.light);
  int simulated = 0, total = 0;
  auto count = [&](const BackendConfig& b) {
    ++total;
    simulated += b.type == "sim";
  };
  for (const auto& a : g.axes) count(a.backend);
  count(g.camera.backend);
  count(g.light.backend);
  if (simulated != 0 && simulated != total)
    throw ConfigError(g.file + ": /: simulated (\"sim\") and hardware backends cannot be mixed: the simulation "
                      "runs on its own clock and images only its own axes");
  if (simulated && !options.sim_material)
    throw ConfigError(g.file + ": the simulated gantry needs a material on its sample");
  Context ctx{g, options, nullptr};
  Devices d;
  for (const auto& a : g.axes) d.axes.push_back(find_backend(kAxisBackends, g, a)(ctx, a));
  d.camera = find_backend(kCameraBackends, g, g.camera)(ctx, g.camera);
  d.light = find_backend(kLightBackends, g, g.light)(ctx, g.light);
  d.sim_world = ctx.world;
  if (ctx.world) d.clock = std::shared_ptr<hw::Clock>(ctx.world, &ctx.world->clock());
  else d.clock = std::make_shared<hw::SteadyClock>();
  return d;
}

}  // namespace gantry::daemon
