#pragma once
// Plans kept on disk between processes (docs/cli.md, "The plan cache"): one entry per key
// (gantryd/formats/plan_cache_file.h) in a folder that dry runs, the service and `gantryd plan` share.
// The cache only saves time: a miss, a damaged entry or a folder that cannot be written means the plan
// is computed, never that a job fails.
#include <filesystem>
#include <optional>
#include <string>

#include "base/verified_files.h"
#include "gantryd/formats/plan_cache_file.h"

namespace gantry::daemon {

class PlanCache {
 public:
  explicit PlanCache(std::filesystem::path folder) : folder_(std::move(folder)) {}

  // The entry of `key`, or nullopt: none, or one that is damaged, foreign or unreadable (logged as a
  // warning naming the file and what is wrong; it is replaced when the plan is stored).
  std::optional<ScanPlan> load(const PlanCacheKey& key, const GantryConfig& g) const;
  // Writes the entry all or nothing (creating the folder); a failure is logged, not thrown.
  void store(const PlanCacheKey& key, const ScanPlan& plan) const;
  std::filesystem::path file_of(const PlanCacheKey& key) const { return folder_ / key.file_name(); }
  const std::filesystem::path& folder() const { return folder_; }
  // Beside the plans: the models whose checksum was checked, trusted while unchanged (FOLDER/verified).
  brdf::VerifiedFiles verified_models() const { return brdf::VerifiedFiles(folder_ / "verified"); }

 private:
  std::filesystem::path folder_;
};

// The running program's identity for plan keys: XXH3-64 of its executable (/proc/self/exe), so that a
// rebuilt planner never reads plans of another build; empty if the executable cannot be read.
const std::string& program_identity();
// A user's cache folder: $XDG_CACHE_HOME/gantryd/plans, else $HOME/.cache/gantryd/plans; nullopt if
// neither variable is set.
std::optional<std::filesystem::path> default_plan_cache_folder();

}  // namespace gantry::daemon
