// (a) Two-arm spherical gantry: a light arm and a camera arm, each with an azimuth joint about the
// sample normal and an elevation joint, over a fixed flat sample. Reaches any pair of directions.
//   light = (sin el_l cos az_l, sin el_l sin az_l, cos el_l), camera likewise.
#include "geometries/arm_math.h"
#include "geometries/registry_entries.h"

namespace gantry {
namespace {

constexpr JointRole kTwoArmRoles[] = {
    {"light_azimuth", true}, {"light_elevation", false}, {"camera_azimuth", true}, {"camera_elevation", false}};

class TwoArmSpherical final : public Geometry {
 public:
  std::string_view name() const override { return "two_arm_spherical"; }
  std::span<const JointRole> roles() const override { return kTwoArmRoles; }

  ArmDirections forward(const Joints& q) const override {
    return {direction_from_angles(q[1], q[0]), direction_from_angles(q[3], q[2])};
  }

  std::vector<Joints> inverse(const ArmDirections& a) const override {
    std::vector<Joints> out;
    for (const auto& l : arm::azimuth_elevation(a.light))
      for (const auto& c : arm::azimuth_elevation(a.camera))
        out.push_back({l.azimuth_rad, l.zenith_rad, c.azimuth_rad, c.zenith_rad});
    return out;
  }
};

}  // namespace

std::unique_ptr<Geometry> make_two_arm_spherical() { return std::make_unique<TwoArmSpherical>(); }

}  // namespace gantry
