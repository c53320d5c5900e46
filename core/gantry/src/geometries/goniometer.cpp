// (b) Three-axis goniometer: a light arm with one elevation joint swinging in the xz plane, and a
// camera arm with an elevation joint and an azimuth joint about the sample normal, measured from the
// light's plane. The sample is fixed. Reaches every isotropic configuration (theta_i, theta_o,
// phi_o - phi_i) after a rotation about the normal.
//   light = (sin e_l, 0, cos e_l),  camera = (sin el_c cos az_c, sin el_c sin az_c, cos el_c).
#include "geometries/arm_math.h"
#include "geometries/registry_entries.h"

namespace gantry {
namespace {

constexpr JointRole kGoniometerRoles[] = {{"light_elevation", false}, {"camera_elevation", false}, {"camera_azimuth", true}};

class Goniometer final : public Geometry {
 public:
  std::string_view name() const override { return "goniometer"; }
  std::span<const JointRole> roles() const override { return kGoniometerRoles; }

  ArmDirections forward(const Joints& q) const override {
    return {direction_from_angles(q[0], 0.0), direction_from_angles(q[1], q[2])};
  }

  std::vector<Joints> inverse(const ArmDirections& a) const override {
    std::vector<Joints> out;
    const auto el = arm::plane_elevation(a.light);
    if (!el) return out;
    for (const auto& c : arm::azimuth_elevation(a.camera)) out.push_back({*el, c.zenith_rad, c.azimuth_rad, 0});
    return out;
  }

  std::vector<double> isotropic_rotations_rad(const ArmDirections& a, int) const override {
    return arm::rotations_into_plane(a.light);
  }
};

}  // namespace

std::unique_ptr<Geometry> make_goniometer() { return std::make_unique<Goniometer>(); }

}  // namespace gantry
