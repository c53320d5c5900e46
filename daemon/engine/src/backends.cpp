// The one table from backend names to device factories (one file each in backends/). A new driver is
// added here and in drivers/; docs/adding-hardware.md.
#include "gantryd/engine/backends.h"

#include "backends/context.h"
#include "brdf/analytic/generator.h"
#include "sim/peers/peer_set.h"
#include "sim/world.h"

namespace gantry::daemon {
namespace {

struct AxisBackend {
  const char* name;
  std::unique_ptr<hw::Axis> (*make)(BackendContext&, const AxisConfig&);
};
struct CameraBackend {
  const char* name;
  std::unique_ptr<hw::Camera> (*make)(BackendContext&, const CameraConfig&);
};
struct LightBackend {
  const char* name;
  std::unique_ptr<hw::Light> (*make)(BackendContext&, const LightConfig&);
};

constexpr AxisBackend kAxisBackends[] = {
    {"sim", make_sim_axis},
    {"modbus", make_modbus_axis},
    {"grbl", make_grbl_axis},
};
constexpr CameraBackend kCameraBackends[] = {
    {"sim", make_sim_camera},
    {"aravis", make_aravis_camera},
};
constexpr LightBackend kLightBackends[] = {
    {"sim", make_sim_light},
    {"serial-light", make_serial_light},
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

sim::SimWorld& BackendContext::sim_world() {
  if (!world) world = std::make_shared<sim::SimWorld>(config, options.sim_material, std::move(options.sim_physics));
  return *world;
}

ConfigNode BackendContext::params(const BackendConfig& b, const std::string& device) {
  const nlohmann::json& j = resolved.emplace_back(peers ? peers->resolve(b.params, device) : b.params);
  return ConfigNode(j, config.file, b.pointer);
}

std::vector<std::string> backend_names() {
  std::vector<std::string> n;
  for (const auto& e : kAxisBackends) n.push_back(std::string("axis:") + e.name);
  for (const auto& e : kCameraBackends) n.push_back(std::string("camera:") + e.name);
  for (const auto& e : kLightBackends) n.push_back(std::string("light:") + e.name);
  return n;
}

void check_backends(const GantryConfig& g) {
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
  if (simulated && sim::peers::PeerSet::described(g))
    throw ConfigError(g.file + ": /simulation/peers: protocol peers serve hardware backends; these devices are \"sim\"");
}

Devices make_devices(const GantryConfig& g, BackendOptions options) {
  check_backends(g);
  const bool simulated = g.camera.backend.type == "sim";
  const bool peers = sim::peers::PeerSet::described(g);
  if ((simulated || peers) && !options.sim_material)
    throw ConfigError(g.file + ": the simulated gantry needs a material on its sample");
  Devices d;
  BackendContext ctx{g, options, nullptr, nullptr, nullptr, {}, {}};
  if (peers) {
    d.peers = std::make_shared<sim::peers::PeerSet>(g, options.sim_material, std::move(options.sim_physics), !options.check_only);
    ctx.peers = d.peers;
    ctx.world = d.peers->world();
    // A drive of its own (readback) keeps its own clock: this one may not run ahead of it.
    ctx.world->clock().skip_waits(options.skip_sim_waits && d.peers->followed_axes().empty());
  }
  if (simulated) ctx.sim_world();
  if (ctx.world) ctx.clock = std::shared_ptr<hw::Clock>(ctx.world, &ctx.world->clock());
  else ctx.clock = std::make_shared<hw::SteadyClock>();
  for (const auto& a : g.axes) {
    auto axis = find_backend(kAxisBackends, g, a)(ctx, a);
    d.axes.push_back(options.wrap_axis ? options.wrap_axis(std::move(axis)) : std::move(axis));
  }
  // Hardware in the loop: the simulated sensor images the positions these drivers read back.
  if (d.peers)
    for (const auto& name : d.peers->followed_axes()) {
      hw::Axis* axis = d.axes[static_cast<std::size_t>(g.axis_index(name))].get();
      ctx.world->follow(name, [axis]() -> std::optional<double> {
        auto st = axis->state();
        if (!st) return std::nullopt;
        return st->position;
      });
    }
  d.camera = find_backend(kCameraBackends, g, g.camera)(ctx, g.camera);
  d.light = find_backend(kLightBackends, g, g.light)(ctx, g.light);
  d.sim_world = ctx.world;
  d.clock = ctx.clock;
  return d;
}

Devices::~Devices() {
  if (sim_world) sim_world->unfollow_all();
}

void validate_devices(const GantryConfig& g) {
  BackendOptions o;
  o.sim_material = std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 1));
  o.check_only = true;
  make_devices(g, std::move(o));
}

}  // namespace gantry::daemon
