#include "sim/peers/peer_set.h"

#include <arpa/inet.h>

#include <cstdlib>
#include <deque>
#include <thread>
#include <stdexcept>

#include "drivers/config/aravis_config.h"
#include "drivers/config/modbus_config.h"
#include "drivers/config/serial_config.h"
#include "sim/peers/drive_peers.h"
#include "sim/peers/gige_camera_peer.h"
#include "sim/peers/grbl_peer.h"
#include "sim/peers/light_peer.h"
#include "sim/peers/modbus_server.h"
#include "sim/peers/pty_pair.h"
#include "sim/sim_axis.h"
#include "sim/sim_camera.h"
#include "sim/sim_light.h"
#include "sim/world.h"

namespace gantry::sim::peers {
namespace {

const nlohmann::json kNoParams = nlohmann::json::object();

void replace_all(nlohmann::json& j, const std::string& value) {
  if (j.is_string() && j.get<std::string>() == "${peer}") j = value;
  else if (j.is_object() || j.is_array())
    for (auto& e : j) replace_all(e, value);
}

bool names_peer(const nlohmann::json& j) {
  if (j.is_string()) return j.get<std::string>() == "${peer}";
  if (j.is_object() || j.is_array())
    for (const auto& e : j)
      if (names_peer(e)) return true;
  return false;
}

// A device served by a peer must reach it through "${peer}": with another endpoint the driver talks to
// a device the simulation does not move, and the simulated camera would image the peer's axes, which
// stand still (a meaningless error). A foreign or real drive is followed instead ({"kind": "readback"}).
void require_peer_endpoint(const GantryConfig& g, const BackendConfig& b, const std::string& name, const ConfigNode& peer) {
  if (names_peer(b.params)) return;
  throw ConfigError(g.file + ": " + b.pointer + ": names no \"${peer}\", yet " + peer.pointer() +
                    " serves a simulated " + name + " there: the driver would talk to a device the simulation does not move, "
                    "and the simulated camera would image one that stands still. Use \"${peer}\", or make the peer "
                    "{\"kind\": \"readback\"} so that the simulation follows the positions this driver reads back");
}

}  // namespace

struct PeerSet::Impl {
  struct Entry {
    std::string name, kind, endpoint;
    std::unique_ptr<PtyPair> pty;
    std::shared_ptr<DrivePeer> drive;
    std::unique_ptr<ModbusServer> server;
    std::unique_ptr<GrblPeer> grbl;
    std::unique_ptr<LightPeer> light;
    std::unique_ptr<GigeCameraPeer> camera;
    std::vector<std::shared_ptr<hw::Axis>> motors;
    std::shared_ptr<SimLight> lamp;
    std::shared_ptr<SimCamera> sensor;
  };
  const GantryConfig* config = nullptr;
  bool start = true;
  std::unique_ptr<TempDir> dir;
  // Copies of the device configs with the simulated devices' parameters (the devices keep references).
  std::deque<AxisConfig> axes;
  std::deque<LightConfig> lights;
  std::deque<CameraConfig> cameras;
  std::vector<Entry> entries;
  std::vector<std::string> followed;  // axes of readback peers
  std::map<std::string, std::unique_ptr<PtyPair>> ptys;  // started together, taken by their peers

  // The pty pair of the peer `name`, started with the others (start_ptys()).
  std::unique_ptr<PtyPair> take_pty(const std::string& name) {
    auto it = ptys.find(name);
    if (it == ptys.end()) return std::make_unique<PtyPair>(dir->path(), name);
    auto p = std::move(it->second);
    ptys.erase(it);
    return p;
  }

  // socat takes about 20 ms to start: the pairs of the peers on a serial line (GRBL, the light, RTU
  // drives) start together. The descriptions are only read here; each peer checks its own.
  void start_ptys(const nlohmann::json& peers) {
    auto text = [](const nlohmann::json& j, const char* key) {
      return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
    };
    for (const auto& [name, spec] : peers.items()) {
      const std::string kind = text(spec, "kind");
      if (kind == "grbl" || kind == "light_controller" || (kind == "modbus_drive" && text(spec, "transport") == "rtu"))
        ptys[name] = std::make_unique<PtyPair>(dir->path(), name, false);
    }
    for (auto& [name, pty] : ptys) pty->ready();
  }

  // The peers stop together: each waits for its own thread's next poll (the fake camera's 100 ms
  // cycle the longest), so one after another would add their waits up.
  ~Impl() {
    std::vector<std::thread> stopping;
    for (auto& e : entries)
      stopping.emplace_back([&e] {
        if (e.server) e.server->stop();
        if (e.grbl) e.grbl->stop();
        if (e.light) e.light->stop();
        if (e.camera) e.camera->stop();
      });
    for (auto& t : stopping) t.join();
  }

  const Entry* find(const std::string& name) const {
    for (const auto& e : entries)
      if (e.name == name) return &e;
    return nullptr;
  }

  // The simulated device's parameters: the peer's "sim" object, with its pointer.
  static BackendConfig sim_backend(const ConfigNode& peer, const std::string& key = "sim") {
    BackendConfig b;
    b.type = "sim";
    b.params = peer.has(key) ? peer.child(key).json() : kNoParams;
    b.pointer = peer.pointer() + "/" + key;
    return b;
  }

  static ConfigNode backend_node(const GantryConfig& g, const BackendConfig& b) { return ConfigNode(b.params, g.file, b.pointer); }

  // An axis (or every axis of a controller) of a real or foreign drive: no peer, the world follows
  // the driver's read-back (hardware in the loop).
  // `link`: where the device's address is (the axis's backend, or the GRBL controller's object).
  void readback(const ConfigNode& p, const std::vector<const AxisConfig*>& served, const BackendConfig& link) {
    p.only_keys({"kind"});
    if (names_peer(link.params))
      throw ConfigError(config->file + ": " + link.pointer + ": names \"${peer}\", but " + p.pointer() +
                        " is a readback peer, which serves nothing: give the device's own address");
    for (const auto* a : served) followed.push_back(a->name);
    Entry e;
    e.name = p.pointer().substr(p.pointer().rfind('/') + 1);
    e.kind = "readback";
    e.endpoint = "the driver's own";
    entries.push_back(std::move(e));
  }

  void modbus_drive(std::shared_ptr<SimWorld> world, const ConfigNode& p, const AxisConfig& a) {
    const GantryConfig& g = *config;
    p.only_keys({"kind", "family", "transport", "sim"});
    if (a.backend.type != "modbus") p.fail("kind", "serves a \"modbus\" axis; " + a.name + "'s backend is \"" + a.backend.type + "\"");
    require_peer_endpoint(g, a.backend, "drive", p);
    const std::string family = p.one_of("family", p.string("family"), {"az", "cia402"});
    const std::string transport = p.one_of("transport", p.string("transport"), {"tcp", "rtu"});
    const ConfigNode b = backend_node(g, a.backend);
    if (!b.has(transport)) b.fail(transport, "missing: the peer serves " + transport);
    AxisConfig sim = a;
    sim.backend = sim_backend(p);
    Entry e;
    e.name = a.name;
    e.kind = "modbus_drive";
    auto motor = std::make_shared<SimAxis>(world, axes.emplace_back(sim));
    e.motors.push_back(motor);
    e.drive = family == "az" ? make_az_drive(motor, drivers::config::parse_count_scale(b)) : make_cia402_drive(motor, drivers::config::parse_count_scale(b));
    const int slave = static_cast<int>(b.integer("slave", 1, 1, 247));
    if (transport == "rtu") drivers::config::parse_rtu(b.child("rtu"));
    if (!start) {
      e.endpoint = transport == "tcp" ? "127.0.0.1:1" : "/dev/null";
    } else if (transport == "tcp") {
      e.server = std::make_unique<ModbusServer>(TcpListen{}, slave, e.drive);
    } else {
      const auto line = drivers::config::parse_rtu(b.child("rtu"));
      e.pty = take_pty(a.name);
      e.server = std::make_unique<ModbusServer>(SerialDevice{e.pty->peer().string(), line.baud, line.parity, line.data_bits, line.stop_bits},
                                                slave, e.drive);
    }
    if (start) {
      e.server->start();
      e.endpoint = transport == "tcp" ? e.server->endpoint() : e.pty->device().string();
    }
    entries.push_back(std::move(e));
  }

  void grbl(std::shared_ptr<SimWorld> world, const ConfigNode& p, const std::string& controller) {
    const GantryConfig& g = *config;
    p.only_keys({"kind", "sim", "single_axis_homing", "settings"});
    GrblPeerOptions options;
    options.single_axis_homing = p.boolean("single_axis_homing", false);
    if (const auto st = p.optional_child("settings")) {
      for (const auto& [key, _] : st->json().items()) {
        const bool digits = !key.empty() && key.size() <= 3 && key.find_first_not_of("0123456789") == std::string::npos;
        const int n = digits ? std::stoi(key) : -1;
        if (n < 0 || n > 255) st->fail(key, "must be a GRBL setting number ($N, 0 to 255)");
        options.settings[static_cast<int>(n)] = st->range(key, 0, 1e9);
      }
    }
    Entry e;
    e.name = controller;
    e.kind = "grbl";
    std::vector<GrblPeerAxis> served;
    for (const auto& a : g.axes) {
      if (a.backend.type != "grbl") continue;
      const auto c = drivers::config::parse_grbl_axis(backend_node(g, a.backend));
      if (c.controller != controller) continue;
      AxisConfig sim = a;
      sim.backend = BackendConfig{"sim", kNoParams, p.pointer() + "/sim/" + a.name};
      if (const auto s = p.optional_child("sim"); s && s->has(a.name)) sim.backend = sim_backend(*s, a.name);
      auto motor = std::make_shared<SimAxis>(world, axes.emplace_back(sim));
      e.motors.push_back(motor);
      served.push_back({c.axis.letter, motor, c.axis.scale});
    }
    if (served.empty()) p.fail("", "no axis names controller " + controller);
    require_peer_endpoint(g, BackendConfig{"grbl", g.raw["controllers"][controller], "/controllers/" + controller}, "GRBL controller", p);
    if (!start) {
      e.endpoint = "/dev/null";
      entries.push_back(std::move(e));
      return;
    }
    e.pty = take_pty(controller);
    e.grbl = std::make_unique<GrblPeer>(e.pty->peer().string(), served, options);
    e.grbl->start();
    e.endpoint = e.pty->device().string();
    entries.push_back(std::move(e));
  }

  void light_controller(std::shared_ptr<SimWorld> world, const ConfigNode& p) {
    p.only_keys({"kind", "sim"});
    if (config->light.backend.type != "serial-light") p.fail("kind", "serves a \"serial-light\" light");
    require_peer_endpoint(*config, config->light.backend, "light controller", p);
    LightConfig sim = config->light;
    sim.backend = sim_backend(p);
    Entry e;
    e.name = "light";
    e.kind = "light_controller";
    e.lamp = std::make_shared<SimLight>(world, lights.emplace_back(sim));
    if (!start) {
      e.endpoint = "/dev/null";
      entries.push_back(std::move(e));
      return;
    }
    e.pty = take_pty("light");
    e.light = std::make_unique<LightPeer>(e.pty->peer().string(), e.lamp);
    e.light->start();
    e.endpoint = e.pty->device().string();
    entries.push_back(std::move(e));
  }

  // "via": another loopback address at which the driver reaches the camera, a network element in
  // front of it (tests/drivers/gige_resend_relay.py: a lossy link to a camera that resends).
  static std::string via_address(const ConfigNode& p) {
    const std::string v = p.string("via");
    in_addr a{};
    if (inet_pton(AF_INET, v.c_str(), &a) != 1 || (ntohl(a.s_addr) >> 24) != 127 || v == "127.0.0.1")
      p.fail("via", "must be a loopback IPv4 address other than the camera's own 127.0.0.1 (traffic stays on loopback)");
    return v;
  }

  void gige_camera(std::shared_ptr<SimWorld> world, const ConfigNode& p) {
    p.only_keys({"kind", "sim", "via"});
    const std::string reached_at = p.has("via") ? via_address(p) : "127.0.0.1";
    if (config->camera.backend.type != "aravis") p.fail("kind", "serves an \"aravis\" camera");
    require_peer_endpoint(*config, config->camera.backend, "camera", p);
    const auto o = drivers::config::parse_aravis_camera(backend_node(*config, config->camera.backend));
    CameraConfig sim = config->camera;
    sim.backend = sim_backend(p);
    Entry e;
    e.name = "camera";
    e.kind = "gige_camera";
    e.sensor = std::make_shared<SimCamera>(world, cameras.emplace_back(sim));
    e.endpoint = reached_at;
    if (!start) {
      entries.push_back(std::move(e));
      return;
    }
    e.camera = std::make_unique<GigeCameraPeer>("127.0.0.1", o.serial.empty() ? "SIMCAM0001" : o.serial, e.sensor, sim, o.gain_db_per_unit);
    e.camera->start();
    entries.push_back(std::move(e));
  }
};

bool PeerSet::described(const GantryConfig& config) {
  return config.raw.contains("simulation") && config.raw["simulation"].is_object() && config.raw["simulation"].contains("peers");
}

PeerSet::PeerSet(const GantryConfig& config, std::shared_ptr<const brdf::Material> truth, std::unique_ptr<Geometry> physics,
                 bool start)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = &config;
  impl_->start = start;
  const ConfigNode peers = ConfigNode(config.raw, config.file).child("simulation").child("peers");
  world_ = std::make_shared<SimWorld>(config, std::move(truth), std::move(physics));
  if (!(world_->settings().time_scale > 0))
    ConfigNode(config.raw, config.file).child("simulation").fail("time_scale", "must be above 0 when protocol peers serve the simulation (they run on their own threads)");
  if (start) {
    impl_->dir = std::make_unique<TempDir>("gantry-peers");
    impl_->start_ptys(peers.json());
  }
  auto need = [&](const std::string& name) {
    if (!peers.has(name)) peers.fail(name, "missing: every device needs a peer when /simulation/peers is given");
  };
  for (const auto& a : config.axes)
    if (a.backend.type != "grbl") need(a.name);
  need("light");
  need("camera");
  for (const auto& [name, spec] : peers.json().items()) {
    const ConfigNode p = peers.child(name);
    const std::string kind = p.string("kind");
    const int axis = config.axis_index(name);
    const bool controller = config.raw.contains("controllers") && config.raw["controllers"].contains(name);
    if (axis >= 0) {
      if (p.one_of("kind", kind, {"modbus_drive", "readback"}) == "readback") impl_->readback(p, {&config.axes[axis]}, config.axes[axis].backend);
      else impl_->modbus_drive(world_, p, config.axes[axis]);
    } else if (controller) {
      if (p.one_of("kind", kind, {"grbl", "readback"}) == "readback") {
        std::vector<const AxisConfig*> served;
        for (const auto& a : config.axes)
          if (a.backend.type == "grbl" && drivers::config::parse_grbl_axis(Impl::backend_node(config, a.backend)).controller == name)
            served.push_back(&a);
        if (served.empty()) p.fail("", "no axis names controller " + name);
        impl_->readback(p, served, BackendConfig{"grbl", config.raw["controllers"][name], "/controllers/" + name});
      } else {
        impl_->grbl(world_, p, name);
      }
    } else if (name == "light") {
      p.one_of("kind", kind, {"light_controller"});
      impl_->light_controller(world_, p);
    } else if (name == "camera") {
      p.one_of("kind", kind, {"gige_camera"});
      impl_->gige_camera(world_, p);
    } else {
      peers.fail(name, "names no axis, controller, \"light\" or \"camera\"");
    }
  }
  for (const auto& a : config.axes)
    if (a.backend.type == "grbl") {
      const auto c = drivers::config::parse_grbl_axis(Impl::backend_node(config, a.backend));
      if (!impl_->find(c.controller)) peers.fail(c.controller, "missing: axis " + a.name + "'s GRBL controller needs a peer");
    }
}

PeerSet::~PeerSet() = default;

const std::string& PeerSet::endpoint(const std::string& name) const {
  const auto* e = impl_->find(name);
  if (!e) throw std::logic_error("no peer serves " + name);
  return e->endpoint;
}

nlohmann::json PeerSet::resolve(const nlohmann::json& params, const std::string& name) const {
  nlohmann::json j = params;
  if (impl_->find(name)) replace_all(j, endpoint(name));
  return j;
}

const std::vector<std::string>& PeerSet::followed_axes() const { return impl_->followed; }

ModbusServer* PeerSet::modbus_server(const std::string& axis) const {
  const auto* e = impl_->find(axis);
  return e ? e->server.get() : nullptr;
}

DrivePeer* PeerSet::drive(const std::string& axis) const {
  const auto* e = impl_->find(axis);
  return e ? e->drive.get() : nullptr;
}

std::vector<std::string> PeerSet::names() const {
  std::vector<std::string> n;
  for (const auto& e : impl_->entries) n.push_back(e.name + " (" + e.kind + " at " + e.endpoint + ")");
  return n;
}

}  // namespace gantry::sim::peers
