#include "gantryd/formats/scan_folder.h"

#include "base/config_node.h"

namespace gantry::daemon {
namespace {

// The document's root, which every one of these files has as an object.
ConfigNode root(const nlohmann::json& doc, const std::string& where) {
  const ConfigNode n(doc, where);
  if (!doc.is_object()) n.fail("", "must be an object");
  return n;
}

}  // namespace

std::optional<std::string> simulated_material_spec(const nlohmann::json& report, const std::string& where) {
  const ConfigNode r = root(report, where);
  const auto seeds = r.optional_child("seeds");
  if (seeds && !seeds->json().is_object()) r.fail("seeds", "must be an object");
  if (!seeds || !seeds->has("simulation")) return std::nullopt;
  const ConfigNode material = r.child("material");
  const std::string spec = material.string("spec");
  if (spec.empty()) material.fail("spec", "must name the simulated material");
  return spec;
}

void require_same_poses(const nlohmann::json& saved_plan, const nlohmann::json& planned_poses, const std::string& where) {
  const ConfigNode poses = root(saved_plan, where).child("poses");
  if (!poses.json().is_array()) poses.fail("", "must be an array");
  if (poses.json() != planned_poses)
    throw ConfigError(where + ": the scan planned other poses than the gantry and model plan now (config or model changed): not resumable");
}

std::vector<std::string> earlier_run_files(const nlohmann::json& run_marker, const std::string& where) {
  const auto files = root(run_marker, where).optional_child("files");
  if (!files) return {};
  std::vector<std::string> names;
  for (std::size_t i = 0; i < files->size(); ++i) {
    const ConfigNode f = files->at(i);
    if (!f.json().is_string()) f.fail("", "must be a file name");
    const std::string& name = f.json().get_ref<const std::string&>();
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos || name.find('\0') != std::string::npos)
      f.fail("", "is not a plain file name");
    names.push_back(name);
  }
  return names;
}

}  // namespace gantry::daemon
