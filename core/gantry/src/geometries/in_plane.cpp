// In-plane gantry: light and camera arms both swing in the xz plane (one signed elevation joint each).
// Only pairs coplanar with the normal are reachable, i.e. phi_d = 0 or 180 deg: the configuration the
// issue uses to exercise the unreachable path and the mask.
//   light = (sin e_l, 0, cos e_l),  camera = (sin e_c, 0, cos e_c).
#include "geometries/arm_math.h"
#include "geometries/registry_entries.h"

namespace gantry {
namespace {

constexpr JointRole kInPlaneRoles[] = {{"light_elevation", false}, {"camera_elevation", false}};

class InPlane final : public Geometry {
 public:
  std::string_view name() const override { return "in_plane"; }
  std::span<const JointRole> roles() const override { return kInPlaneRoles; }

  ArmDirections forward(const Joints& q) const override {
    return {direction_from_angles(q[0], 0.0), direction_from_angles(q[1], 0.0)};
  }

  std::vector<Joints> inverse(const ArmDirections& a) const override {
    const auto l = arm::plane_elevation(a.light);
    const auto c = arm::plane_elevation(a.camera);
    if (!l || !c) return {};
    return {Joints{*l, *c, 0, 0}};
  }

  std::vector<double> isotropic_rotations_rad(const ArmDirections& a, int) const override {
    return arm::rotations_into_plane(a.light);
  }
};

}  // namespace

std::unique_ptr<Geometry> make_in_plane() { return std::make_unique<InPlane>(); }

}  // namespace gantry
