#pragma once
// The measurement geometries of the instruments a QC lab uses, in the surface frame (normal +z, the
// plane of measurement y = 0, the light on the +x side). Angles are radians unless named _deg.
//
// Multi-angle colour (ASTM E2194, DIN 6175-2): illumination at 45 deg, view at an aspecular angle
// measured from the mirror direction towards the light; -15 deg lies beyond the mirror direction.
//
// Specular gloss (ASTM D523-14, Table 1; ISO 2813): incidence 20, 60 or 85 deg, a source image and a
// receptor field that are rectangles of the given angular sizes (in the plane of measurement x
// perpendicular to it) centred on the incidence and the mirror directions.
#include <array>

#include <Eigen/Core>

namespace brdf::qc {

inline constexpr double kColourIlluminationDeg = 45.0;
inline constexpr std::array<double, 6> kAspecularDeg{-15.0, 15.0, 25.0, 45.0, 75.0, 110.0};

// The light of the colour geometry and the view at an aspecular angle (unit vectors).
Eigen::Vector3d colour_light(double illumination_rad);
Eigen::Vector3d aspecular_view(double illumination_rad, double aspecular_rad);

struct GlossGeometry {
  double angle_deg;
  double source_in_plane_deg, source_perpendicular_deg;
  double receptor_in_plane_deg, receptor_perpendicular_deg;
};

// Nominal values of ASTM D523 Table 1 (the standard's tolerances are +-0.10 .. +-0.5 deg).
inline constexpr std::array<GlossGeometry, 3> kGlossGeometries{{
    {20.0, 0.75, 2.5, 1.80, 3.6},
    {60.0, 0.75, 2.5, 4.4, 11.7},
    {85.0, 0.75, 2.5, 4.0, 6.0},
}};

// The primary gloss standard: polished black glass of refractive index 1.567 (sodium D line) has
// 100 gloss units at every geometry.
inline constexpr double kBlackGlassIndex = 1.567;

// Unpolarised Fresnel reflectance of a smooth dielectric of real index n in air (Born and Wolf, Sec. 1.5.2):
//   R = (r_s^2 + r_p^2) / 2,  r_s = (cos i - n cos t) / (cos i + n cos t),  r_p = (n cos i - cos t) / (n cos i + cos t),
//   sin t = sin i / n.
double fresnel_unpolarised(double cos_i, double n);

// A direction at in-plane offset u and perpendicular offset v (radians) from the direction at angle
// theta from the normal in the plane of measurement, on the +x side (sign +1) or the -x side (-1):
//   (s sin(theta + u) cos v, sin v, cos(theta + u) cos v),   d omega = cos v du dv.
Eigen::Vector3d aperture_direction(double theta_rad, double u_rad, double v_rad, double side);

}  // namespace brdf::qc
