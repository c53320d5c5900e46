#pragma once
// The gantry description (config/*.json, docs/gantry-config.md): axes, kinematic geometry, constraints,
// sample, light, camera, white tile and measurement settings. Values keep the file's units (degrees,
// millimetres, microseconds) where the name says so; angles named _rad are converted on reading.
// Parsing validates every field and throws ConfigError naming the JSON pointer, the value and the bound.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/config_node.h"
#include "gantry/hw/axis.h"

namespace gantry {

using hw::AxisKind;

// A device's backend: the name that selects the implementation (daemon/backends.cpp) and its own
// parameters, which the backend validates itself.
struct BackendConfig {
  std::string type;
  nlohmann::json params = nlohmann::json::object();
  std::string pointer;  // JSON pointer of the backend object, for the backend's error messages
};

// An axis: what the devices know of it (hw::AxisSpec) and how it is reached.
struct AxisConfig : hw::AxisSpec {
  BackendConfig backend;
  std::string pointer;
};

struct GeometryConfig {
  std::string type;                           // geometry registry name (core/gantry/src/geometry_registry.cpp)
  std::map<std::string, std::string> axes;    // geometry role -> axis name
  std::string pointer;
};

// An arm may not enter a box in (azimuth, zenith) of its direction (e.g. a column or the tile slide).
struct ForbiddenZone {
  std::string arm;  // "light" or "camera"
  double azimuth_min_rad = 0, azimuth_max_rad = 0;  // azimuth of the arm direction, wrapped into the range
  double zenith_min_rad = 0, zenith_max_rad = 0;
  std::string reason;
};

struct ConstraintConfig {
  double max_zenith_rad = 0;        // light and camera no closer to grazing than this
  double min_separation_rad = 0;    // angle between light and camera directions
  // theta_h below which a sample would average over the specular peak: by default the gantry's
  // angular resolution (constraints.h); /constraints/min_theta_h_deg overrides it.
  std::optional<double> min_theta_h_rad;
  std::vector<ForbiddenZone> forbidden;
};

struct SampleConfig {
  double width_mm = 0, height_mm = 0;
  double roi_radius_mm = 0;  // the camera measures a disc of this radius at the sample centre
};

struct LightConfig {
  double distance_mm = 0;           // source to sample centre
  double source_radius_mm = 0;      // emitting disc (finite solid angle)
  double beam_half_angle_rad = 0;   // the lit cone must contain the whole ROI
  double warmup_s = 0;              // wait after switching on before calibrating
  BackendConfig backend;
};

enum class SensorKind { mono, bayer_rggb };

// A camera's sensor, after binning, holds at most this many pixels (/camera/width_px x height_px).
inline constexpr long kMaxCameraPixels = 8192L * 8192L;

struct CameraConfig {
  double distance_mm = 0;           // entrance pupil to sample centre
  double focal_length_mm = 0;
  double f_number = 0;
  double pixel_pitch_um = 0;
  int width_px = 0, height_px = 0;
  SensorKind sensor = SensorKind::bayer_rggb;
  int bits = 12;                    // 8, 12 or 16
  int min_roi_pixels = 0;           // the ROI's image must hold at least this many pixels
  double exposure_min_us = 0, exposure_max_us = 0;
  double gain_max_db = 0;
  BackendConfig backend;
};

struct TileConfig {
  std::array<double, 3> reflectance{};  // hemispherical reflectance per channel (Lambertian part)
  // Optional tabulated shape: f_tile = reflectance / pi * factor(theta_o), linear in the zenith angle.
  std::vector<double> factor_zenith_rad, factor;
  std::string axis;                     // the axis that slides the tile over the sample
  double in_position = 0, out_position = 0;
  double light_zenith_rad = 0, camera_zenith_rad = 0;  // calibration geometry
  double max_age_s = 0;                 // a calibration older than this is repeated
  // f_tile [1/sr] at a light and view zenith (isotropic tile).
  double brdf(int channel, double view_zenith_rad) const;
};

struct MeasurementConfig {
  double initial_exposure_us = 0;
  double gain_db = 0;
  double low_fraction = 0.25;   // well exposed: the ROI's 99th percentile at least this much of full scale
  double high_fraction = 0.9;   // ... and no ROI pixel above this
  int max_brackets = 6;
  int dark_frames = 4;
  double settle_s = 0;          // after every move
  double planning_exposure_s = 0;  // exposure time assumed per pose when planning
  int move_retries = 2;
  int grab_retries = 3;
  double move_timeout_margin_s = 5;  // wait = planned move time x 2 + margin
  // [real s] how long a device that stopped answering is reconnected (with backoff) before the scan
  // gives it up: a drive that reboots within it does not end the scan.
  double outage_budget_s = 10;
};

struct GantryConfig {
  std::string file;
  std::string name;
  std::string hash;             // checksum of the canonical JSON (report provenance)
  std::vector<AxisConfig> axes;
  GeometryConfig geometry;
  ConstraintConfig constraints;
  SampleConfig sample;
  LightConfig light;
  CameraConfig camera;
  TileConfig tile;
  MeasurementConfig measurement;
  nlohmann::json raw;           // the whole document (backends read their own sections)

  const AxisConfig& axis(const std::string& name) const;  // aborts on an unknown name (validated on parsing)
  int axis_index(const std::string& name) const;          // -1 if unknown
};

GantryConfig parse_gantry_config(const nlohmann::json& j, const std::string& file);
GantryConfig load_gantry_config(const std::string& path);

}  // namespace gantry
