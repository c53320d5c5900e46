#pragma once
// The one home of the unit conversions between angles and times (files and configs hold degrees and
// microseconds; the core computes in radians and seconds). Drivers convert counts to units with the
// scale of their own config (`CountScale` in drivers/include/drivers/registers.h).
#include <numbers>

namespace brdf {

inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

constexpr double deg_to_rad(double deg) { return deg * kRadPerDeg; }
constexpr double rad_to_deg(double rad) { return rad * kDegPerRad; }
constexpr double us_to_s(double us) { return us * 1e-6; }
constexpr double s_to_us(double s) { return s * 1e6; }

}  // namespace brdf
