// The one table from /geometry/type names to geometries.
#include "gantry/geometry.h"
#include "geometries/registry_entries.h"

namespace gantry {
namespace {

struct Entry {
  const char* name;
  std::unique_ptr<Geometry> (*make)();
};

constexpr Entry kGeometries[] = {
    {"two_arm_spherical", make_two_arm_spherical},
    {"goniometer", make_goniometer},
    {"in_plane", make_in_plane},
};

}  // namespace

std::unique_ptr<Geometry> make_geometry(std::string_view type) {
  for (const auto& e : kGeometries)
    if (type == e.name) return e.make();
  return nullptr;
}

std::vector<std::string> geometry_names() {
  std::vector<std::string> n;
  for (const auto& e : kGeometries) n.emplace_back(e.name);
  return n;
}

}  // namespace gantry
