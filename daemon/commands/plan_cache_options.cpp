#include "base/error.h"
#include "commands.h"
#include "gantryd/engine/plan_cache.h"

namespace gantry::daemon::cli {

void add_plan_cache_options(CLI::App& app, std::string& folder, bool& off) {
  app.add_option("--plan-cache", folder,
                 "Folder of the plan cache, shared by dry runs, plans and the service of this user "
                 "(default: $XDG_CACHE_HOME/gantryd/plans, else ~/.cache/gantryd/plans)");
  app.add_flag("--no-plan-cache", off, "Plan every time; read and write no plan cache");
}

std::optional<std::filesystem::path> plan_cache_folder(const std::string& folder, bool off) {
  if (off && !folder.empty()) throw brdf::InputError("--plan-cache " + folder + " and --no-plan-cache: give one of them");
  if (off) return std::nullopt;
  if (!folder.empty()) return std::filesystem::path(folder);
  return default_plan_cache_folder();
}

std::optional<PlanCache> plan_cache_of(const std::string& folder, bool off) {
  const auto f = plan_cache_folder(folder, off);
  return f ? std::optional<PlanCache>(*f) : std::nullopt;
}

}  // namespace gantry::daemon::cli
