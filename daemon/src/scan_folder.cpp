#include "gantryd/scan_folder.h"

#include "brdf/error.h"

namespace gantry::daemon {
namespace {

[[noreturn]] void refuse(const std::string& where, const std::string& pointer, const std::string& what) {
  throw brdf::InputError(where + ": " + pointer + ": " + what);
}

const nlohmann::json& object_at(const nlohmann::json& doc, const std::string& where) {
  if (!doc.is_object()) refuse(where, "/", std::string("expected a JSON object, found ") + doc.type_name());
  return doc;
}

}  // namespace

std::optional<std::string> simulated_material_spec(const nlohmann::json& report, const std::string& where) {
  const nlohmann::json& r = object_at(report, where);
  const auto seeds = r.find("seeds");
  if (seeds == r.end()) return std::nullopt;
  if (!seeds->is_object()) refuse(where, "/seeds", std::string("expected an object, found ") + seeds->type_name());
  if (!seeds->contains("simulation")) return std::nullopt;
  const auto material = r.find("material");
  if (material == r.end()) refuse(where, "/material", "missing (a simulated scan's report names its material)");
  if (!material->is_object()) refuse(where, "/material", std::string("expected an object, found ") + material->type_name());
  const auto spec = material->find("spec");
  if (spec == material->end() || !spec->is_string()) refuse(where, "/material/spec", "expected the material's spec as a string");
  if (spec->get_ref<const std::string&>().empty()) refuse(where, "/material/spec", "empty");
  return spec->get<std::string>();
}

void require_same_poses(const nlohmann::json& saved_plan, const nlohmann::json& planned_poses, const std::string& where) {
  const nlohmann::json& p = object_at(saved_plan, where);
  const auto poses = p.find("poses");
  if (poses == p.end() || !poses->is_array()) refuse(where, "/poses", "expected the planned poses as an array");
  if (*poses != planned_poses)
    throw brdf::InputError(where + ": the scan planned other poses than the gantry and model plan now (config or model changed): not resumable");
}

std::vector<std::string> earlier_run_files(const nlohmann::json& run_marker, const std::string& where) {
  const nlohmann::json& m = object_at(run_marker, where);
  const auto files = m.find("files");
  if (files == m.end()) return {};
  if (!files->is_array()) refuse(where, "/files", std::string("expected an array of file names, found ") + files->type_name());
  std::vector<std::string> names;
  for (std::size_t i = 0; i < files->size(); ++i) {
    const nlohmann::json& f = (*files)[i];
    const std::string pointer = "/files/" + std::to_string(i);
    if (!f.is_string()) refuse(where, pointer, std::string("expected a file name, found ") + f.type_name());
    const std::string& name = f.get_ref<const std::string&>();
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos || name.find('\0') != std::string::npos)
      refuse(where, pointer, "\"" + name + "\" is not a plain file name");
    names.push_back(name);
  }
  return names;
}

}  // namespace gantry::daemon
