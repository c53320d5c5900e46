#include "gantry/config.h"

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "base/checksum.h"
#include "base/units.h"
#include "gantry/geometry.h"

namespace gantry {
namespace {

// A calibration reference: a diffuse standard reflects 1-100 %, and its BRDF stays within a factor
// of 4 of Lambertian at the zeniths a gantry uses (Spectralon: within about 1.5 up to 75 deg).
constexpr double kMinTileReflectance = 0.01;
constexpr double kMinTileFactor = 0.25, kMaxTileFactor = 4;

BackendConfig parse_backend(const ConfigNode& parent) {
  const ConfigNode b = parent.child("backend");
  BackendConfig c;
  c.type = b.string("type");
  c.params = b.json();
  c.pointer = b.pointer();
  return c;
}

AxisConfig parse_axis(const ConfigNode& n) {
  n.only_keys({"name", "type", "limits", "max_velocity", "acceleration", "home", "tolerance", "backend"});
  AxisConfig a;
  a.pointer = n.pointer();
  a.name = n.string("name");
  if (a.name.empty()) n.fail("name", "must not be empty");
  // Names that faults use for other devices and stages (hw/status.h).
  for (const char* reserved : {"camera", "light", "planner", "measurement", "motion", "calibration"})
    if (a.name == reserved) n.fail("name", std::string("is reserved (faults of the ") + reserved + " carry it): name the axis otherwise");
  const std::string type = n.one_of("type", n.string("type"), {"rotary", "linear"});
  a.kind = type == "rotary" ? AxisKind::rotary : AxisKind::linear;
  const auto lim = n.numbers("limits", 2);
  if (!(lim[0] < lim[1])) n.fail("limits", "the lower limit must be below the upper one");
  if (a.kind == AxisKind::rotary && (lim[0] < -720 || lim[1] > 720))
    n.fail("limits", "rotary limits are degrees and must lie within [-720, 720] (radians given?)");
  a.min = lim[0];
  a.max = lim[1];
  // Physical bounds: a slower or softer axis than this would take days for a move.
  a.max_velocity = n.range("max_velocity", 1e-3, 1e5);
  a.acceleration = n.range("acceleration", 1e-3, 1e7);
  a.tolerance = n.range("tolerance", 0.01, 1e-6, 10);
  const ConfigNode h = n.child("home");
  h.only_keys({"position", "direction"});
  a.home_position = h.number("position");
  if (a.home_position < a.min || a.home_position > a.max)
    h.fail("position", "must lie within the axis limits [" + std::to_string(a.min) + ", " + std::to_string(a.max) + "]");
  a.home_direction = h.one_of("direction", h.string("direction"), {"negative", "positive"}) == "negative" ? -1 : 1;
  a.backend = parse_backend(n);
  return a;
}

// The axis a string member names, which must exist and be of `kind`.
const AxisConfig& named_axis(const ConfigNode& n, const std::string& key, const std::vector<AxisConfig>& axes,
                             AxisKind kind) {
  const std::string name = n.string(key);
  for (const auto& a : axes) {
    if (a.name != name) continue;
    if (a.kind != kind) n.fail(key, kind == AxisKind::rotary ? "must name a rotary axis" : "must name a linear axis");
    return a;
  }
  n.fail(key, "names no axis in /axes");
}

GeometryConfig parse_geometry(const ConfigNode& n, const std::vector<AxisConfig>& axes) {
  n.only_keys({"type", "axes"});
  GeometryConfig g;
  g.pointer = n.pointer();
  std::string list;
  for (const auto& name : geometry_names()) list += (list.empty() ? "" : ", ") + name;
  g.type = n.string("type");
  auto geometry = make_geometry(g.type);
  if (!geometry) n.fail("type", "unknown geometry (known: " + list + ")");
  const ConfigNode ax = n.child("axes");
  std::vector<std::string> roles;
  for (const auto& r : geometry->roles()) roles.emplace_back(r.name);
  ax.only_keys(roles);
  for (const auto& r : geometry->roles()) {
    const std::string axis = named_axis(ax, r.name, axes, AxisKind::rotary).name;
    for (const auto& [role, other] : g.axes)
      if (other == axis) ax.fail(r.name, "axis already drives role " + role);
    g.axes[r.name] = axis;
  }
  return g;
}

ConstraintConfig parse_constraints(const ConfigNode& n) {
  n.only_keys({"max_zenith_deg", "min_separation_deg", "min_theta_h_deg", "forbidden_zones"});
  ConstraintConfig c;
  const double z = n.number("max_zenith_deg");
  n.above("max_zenith_deg", z, 0);
  n.at_most("max_zenith_deg", z, 90);
  c.max_zenith_rad = z * brdf::kRadPerDeg;
  const double s = n.number("min_separation_deg");
  n.at_least("min_separation_deg", s, 0);
  n.at_most("min_separation_deg", s, 180);
  c.min_separation_rad = s * brdf::kRadPerDeg;
  if (n.has("min_theta_h_deg"))
    c.min_theta_h_rad = n.at_most("min_theta_h_deg", n.at_least("min_theta_h_deg", n.number("min_theta_h_deg"), 0), 10) * brdf::kRadPerDeg;
  if (auto zones = n.optional_child("forbidden_zones")) {
    for (std::size_t i = 0; i < zones->size(); ++i) {
      const ConfigNode zn = zones->at(i);
      zn.only_keys({"arm", "azimuth_deg", "zenith_deg", "reason"});
      ForbiddenZone f;
      f.arm = zn.one_of("arm", zn.string("arm"), {"light", "camera"});
      const auto az = zn.numbers("azimuth_deg", 2);
      const auto ze = zn.numbers("zenith_deg", 2);
      if (!(az[0] < az[1])) zn.fail("azimuth_deg", "the first bound must be below the second");
      if (!(ze[0] < ze[1]) || ze[0] < 0 || ze[1] > 90) zn.fail("zenith_deg", "must be an increasing range within [0, 90]");
      f.azimuth_min_rad = az[0] * brdf::kRadPerDeg;
      f.azimuth_max_rad = az[1] * brdf::kRadPerDeg;
      f.zenith_min_rad = ze[0] * brdf::kRadPerDeg;
      f.zenith_max_rad = ze[1] * brdf::kRadPerDeg;
      f.reason = zn.string("reason", "forbidden zone " + std::to_string(i));
      c.forbidden.push_back(f);
    }
  }
  return c;
}

SampleConfig parse_sample(const ConfigNode& n) {
  n.only_keys({"width_mm", "height_mm", "roi_radius_mm"});
  SampleConfig s;
  s.width_mm = n.range("width_mm", 0.1, 1e4);
  s.height_mm = n.range("height_mm", 0.1, 1e4);
  s.roi_radius_mm = n.range("roi_radius_mm", 0.01, 1e4);
  n.at_most("roi_radius_mm", s.roi_radius_mm, std::min(s.width_mm, s.height_mm) / 2);
  return s;
}

LightConfig parse_light(const ConfigNode& n) {
  n.only_keys({"distance_mm", "source_radius_mm", "beam_half_angle_deg", "warmup_s", "backend"});
  LightConfig l;
  l.distance_mm = n.range("distance_mm", 1, 1e5);
  l.source_radius_mm = n.at_least("source_radius_mm", n.number("source_radius_mm"), 0);
  n.at_most("source_radius_mm", l.source_radius_mm, l.distance_mm / 4);
  const double b = n.number("beam_half_angle_deg");
  n.above("beam_half_angle_deg", b, 0);
  n.at_most("beam_half_angle_deg", b, 89);
  l.beam_half_angle_rad = b * brdf::kRadPerDeg;
  l.warmup_s = n.range("warmup_s", 0, 0, 86400);
  l.backend = parse_backend(n);
  return l;
}

CameraConfig parse_camera(const ConfigNode& n) {
  n.only_keys({"distance_mm", "focal_length_mm", "f_number", "pixel_pitch_um", "width_px", "height_px", "sensor",
               "bits", "min_roi_pixels", "exposure_us", "gain_max_db", "backend"});
  CameraConfig c;
  c.distance_mm = n.range("distance_mm", 1, 1e5);
  c.focal_length_mm = n.range("focal_length_mm", 0.1, 1e4);
  n.at_most("focal_length_mm", c.focal_length_mm, c.distance_mm / 2);
  c.f_number = n.range("f_number", 0.5, 1000);
  c.pixel_pitch_um = n.range("pixel_pitch_um", 0.1, 1000);
  c.width_px = static_cast<int>(n.integer("width_px", 16, 16384));
  c.height_px = static_cast<int>(n.integer("height_px", 16, 16384));
  // The largest GigE Vision sensors have about 65 Mpx (9344 x 7000); each frame is held whole.
  if (static_cast<long>(c.width_px) * c.height_px > kMaxCameraPixels)
    n.fail("height_px", "width_px x height_px = " + std::to_string(static_cast<long>(c.width_px) * c.height_px) +
                            " px, at most " + std::to_string(kMaxCameraPixels) + " (8192 x 8192)");
  c.sensor = n.one_of("sensor", n.string("sensor"), {"mono", "bayer_rggb"}) == "mono" ? SensorKind::mono : SensorKind::bayer_rggb;
  c.bits = static_cast<int>(n.integer("bits", 8, 16));
  if (c.bits != 8 && c.bits != 12 && c.bits != 16) n.fail("bits", "must be 8, 12 or 16");
  c.min_roi_pixels = static_cast<int>(n.integer("min_roi_pixels", 1, static_cast<long>(c.width_px) * c.height_px));
  const auto e = n.numbers("exposure_us", 2);
  if (!(e[0] >= 0.001 && e[0] < e[1] && e[1] <= 1e9)) n.fail("exposure_us", "must be [min, max] with 0.001 <= min < max <= 1e9");
  c.exposure_min_us = e[0];
  c.exposure_max_us = e[1];
  c.gain_max_db = n.range("gain_max_db", 0, 100);
  c.backend = parse_backend(n);
  return c;
}

TileConfig parse_tile(const ConfigNode& n, const std::vector<AxisConfig>& axes) {
  n.only_keys({"reflectance", "factor_zenith_deg", "factor", "axis", "in_position", "out_position",
               "light_zenith_deg", "camera_zenith_deg", "max_age_s"});
  TileConfig t;
  const auto r = n.numbers("reflectance", 3);
  for (int c = 0; c < 3; ++c)
    if (!(r[c] >= kMinTileReflectance && r[c] <= 1))
      n.fail("reflectance", "each channel must lie within [0.01, 1] (a reference tile reflects at least 1 %)");
  t.reflectance = {r[0], r[1], r[2]};
  if (n.has("factor_zenith_deg") || n.has("factor")) {
    const std::size_t k = n.child("factor_zenith_deg").size();
    if (k < 2) n.fail("factor_zenith_deg", "needs at least 2 angles");
    const auto z = n.numbers("factor_zenith_deg", k);
    const auto f = n.numbers("factor", k);
    for (std::size_t i = 0; i < k; ++i) {
      if (i > 0 && !(z[i] > z[i - 1])) n.fail("factor_zenith_deg", "angles must increase");
      if (z[i] < 0 || z[i] > 90) n.fail("factor_zenith_deg", "angles must lie within [0, 90]");
      if (!(f[i] >= kMinTileFactor && f[i] <= kMaxTileFactor))
        n.fail("factor", "factors must lie within [0.25, 4] (a reference tile is near-Lambertian)");
      t.factor_zenith_rad.push_back(z[i] * brdf::kRadPerDeg);
      t.factor.push_back(f[i]);
    }
  }
  const AxisConfig* found = &named_axis(n, "axis", axes, AxisKind::linear);
  t.axis = found->name;
  t.in_position = n.number("in_position");
  t.out_position = n.number("out_position");
  for (const char* key : {"in_position", "out_position"}) {
    const double v = n.number(key);
    if (v < found->min || v > found->max)
      n.fail(key, "must lie within the limits of axis " + t.axis + " [" + std::to_string(found->min) + ", " +
                      std::to_string(found->max) + "]");
  }
  if (std::abs(t.in_position - t.out_position) < 10 * found->tolerance)
    n.fail("in_position", "must differ from out_position");
  t.light_zenith_rad = n.at_most("light_zenith_deg", n.at_least("light_zenith_deg", n.number("light_zenith_deg"), 0), 80) * brdf::kRadPerDeg;
  t.camera_zenith_rad = n.at_most("camera_zenith_deg", n.at_least("camera_zenith_deg", n.number("camera_zenith_deg"), 0), 80) * brdf::kRadPerDeg;
  t.max_age_s = n.range("max_age_s", 1, 1e7);
  return t;
}

MeasurementConfig parse_measurement(const ConfigNode& n, const CameraConfig& cam) {
  n.only_keys({"initial_exposure_us", "gain_db", "low_fraction", "high_fraction", "max_brackets", "dark_frames",
               "settle_s", "planning_exposure_s", "move_retries", "grab_retries", "move_timeout_margin_s",
               "outage_budget_s"});
  MeasurementConfig m;
  m.initial_exposure_us = n.number("initial_exposure_us");
  n.at_least("initial_exposure_us", m.initial_exposure_us, cam.exposure_min_us);
  n.at_most("initial_exposure_us", m.initial_exposure_us, cam.exposure_max_us);
  m.gain_db = n.at_most("gain_db", n.at_least("gain_db", n.number("gain_db", 0), 0), cam.gain_max_db);
  m.low_fraction = n.above("low_fraction", n.number("low_fraction", 0.25), 0);
  m.high_fraction = n.at_most("high_fraction", n.number("high_fraction", 0.9), 1);
  if (!(m.low_fraction < m.high_fraction)) n.fail("low_fraction", "must be below high_fraction");
  m.max_brackets = static_cast<int>(n.integer("max_brackets", 6, 1, 16));
  m.dark_frames = static_cast<int>(n.integer("dark_frames", 4, 1, 64));
  m.settle_s = n.range("settle_s", 0, 0, 600);
  m.planning_exposure_s = n.range("planning_exposure_s", 0, 0, 600);
  m.move_retries = static_cast<int>(n.integer("move_retries", 2, 0, 10));
  m.grab_retries = static_cast<int>(n.integer("grab_retries", 3, 0, 10));
  m.move_timeout_margin_s = n.range("move_timeout_margin_s", 5, 0.001, 3600);
  m.outage_budget_s = n.range("outage_budget_s", 10, 0, 600);
  return m;
}

}  // namespace

double TileConfig::brdf(int channel, double view_zenith_rad) const {
  double f = 1.0;
  if (!factor.empty()) {
    const auto& z = factor_zenith_rad;
    if (view_zenith_rad <= z.front()) f = factor.front();
    else if (view_zenith_rad >= z.back()) f = factor.back();
    else {
      std::size_t i = 1;
      while (z[i] < view_zenith_rad) ++i;
      const double t = (view_zenith_rad - z[i - 1]) / (z[i] - z[i - 1]);
      f = factor[i - 1] + t * (factor[i] - factor[i - 1]);
    }
  }
  return reflectance[channel] / std::numbers::pi * f;
}

const AxisConfig& GantryConfig::axis(const std::string& n) const {
  const int i = axis_index(n);
  if (i < 0) std::abort();
  return axes[i];
}

int GantryConfig::axis_index(const std::string& n) const {
  for (std::size_t i = 0; i < axes.size(); ++i)
    if (axes[i].name == n) return static_cast<int>(i);
  return -1;
}

GantryConfig parse_gantry_config(const nlohmann::json& j, const std::string& file) {
  const ConfigNode root(j, file);
  root.only_keys({"name", "description", "axes", "geometry", "constraints", "sample", "light", "camera", "white_tile",
                  "measurement", "simulation", "controllers"});
  GantryConfig g;
  g.file = file;
  g.raw = j;
  g.name = root.string("name");
  const ConfigNode axes = root.child("axes");
  if (axes.size() == 0) axes.fail("", "must list at least one axis");
  for (std::size_t i = 0; i < axes.size(); ++i) {
    AxisConfig a = parse_axis(axes.at(i));
    for (const auto& b : g.axes)
      if (b.name == a.name) axes.at(i).fail("name", "duplicate axis name");
    g.axes.push_back(std::move(a));
  }
  g.geometry = parse_geometry(root.child("geometry"), g.axes);
  g.constraints = parse_constraints(root.child("constraints"));
  g.sample = parse_sample(root.child("sample"));
  g.light = parse_light(root.child("light"));
  g.camera = parse_camera(root.child("camera"));
  g.tile = parse_tile(root.child("white_tile"), g.axes);
  for (const auto& [role, axis] : g.geometry.axes)
    if (axis == g.tile.axis) root.child("white_tile").fail("axis", "is a geometry axis");
  g.measurement = parse_measurement(root.child("measurement"), g.camera);
  const std::string canon = j.dump();
  g.hash = brdf::hex64(brdf::checksum64(canon.data(), canon.size()));
  return g;
}

GantryConfig load_gantry_config(const std::string& path) { return parse_gantry_config(read_json_file(path), path); }

}  // namespace gantry
