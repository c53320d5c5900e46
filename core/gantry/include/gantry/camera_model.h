#pragma once
// Pinhole model of the camera on its arm, looking at the sample centre from camera.distance_mm along
// its arm direction. Sensor pixel (u, v) has its centre at (u + 0.5, v + 0.5); u grows along `right`,
// v along `down`. Lengths in millimetres.
#include <optional>

#include <Eigen/Geometry>

#include "gantry/config.h"
#include "gantry/hw/camera.h"

namespace gantry {

struct CameraPose {
  Eigen::Vector3d position_mm;
  Eigen::Vector3d forward, right, down;  // orthonormal; forward points at the sample centre
};

using hw::Region;

// The format a configured sensor delivers (mono or RGGB, 8, 12 or 16 bits).
hw::PixelFormat pixel_format_of(const CameraConfig& c);

CameraPose camera_pose(const CameraConfig& c, const Eigen::Vector3d& camera_direction);
// Sensor coordinates of a scene point (must lie in front of the camera).
Eigen::Vector2d project(const CameraConfig& c, const CameraPose& p, const Eigen::Vector3d& point_mm);
// Where the ray through sensor coordinates (u, v) meets the sample plane z = 0.
std::optional<Eigen::Vector3d> sample_point(const CameraConfig& c, const CameraPose& p, double u, double v);
// The smallest window holding the image of the ROI disc plus `margin_px`, clipped to the sensor;
// Bayer sensors get even offsets and sizes so that the colour pattern is unchanged.
Region roi_region(const CameraConfig& c, const SampleConfig& s, const CameraPose& p, int margin_px);
// The window every roi_region(c, s, camera_pose(c, dir), margin_px) falls in, over the hemisphere of
// camera directions (zenith 0 to 89 deg): the camera looks at the sample centre from one distance,
// so the ROI images about the sensor centre, largest seen from the normal. What a measurement can
// need before the pose is known (the dark frames, taken while the lamp is off).
Region roi_window(const CameraConfig& c, const SampleConfig& s, int margin_px);
// Whether the whole ROI boundary images inside the sensor.
bool roi_inside_sensor(const CameraConfig& c, const SampleConfig& s, const CameraPose& p);
// Pixels in the ROI's image, to first order: pi r^2 cos(theta_o) / (pitch d / f)^2.
double roi_pixel_count(const CameraConfig& c, const SampleConfig& s, double view_zenith_rad);

}  // namespace gantry
