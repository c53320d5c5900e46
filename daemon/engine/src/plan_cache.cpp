#include "gantryd/engine/plan_cache.h"

#include <cstdlib>
#include <fstream>
#include <vector>

#include <spdlog/spdlog.h>

#include "base/checksum.h"
#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"

namespace gantry::daemon {

std::optional<ScanPlan> PlanCache::load(const PlanCacheKey& key, const GantryConfig& g) const {
  const std::filesystem::path file = file_of(key);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  try {
    // Not noted as an input: a damaged entry is replaced by the plan computed instead.
    const std::string text = brdf::read_file_unnoted(file, brdf::kMaxJsonBytes, "plan cache entry");
    return parse_plan_cache_entry(text, key, g, file.string());
  } catch (const std::exception& e) {
    spdlog::warn("plan cache: {}; planning again", e.what());
    return std::nullopt;
  }
}

void PlanCache::store(const PlanCacheKey& key, const ScanPlan& plan) const {
  try {
    std::filesystem::create_directories(folder_);
    brdf::write_output_file(file_of(key), plan_cache_entry(key, plan), "plan cache entry");
  } catch (const std::exception& e) {
    spdlog::warn("plan cache: not kept: {}", e.what());
  }
}

const std::string& program_identity() {
  static const std::string id = [] {
    std::ifstream in("/proc/self/exe", std::ios::binary);
    if (!in) return std::string();
    brdf::Xxh3 sum;
    std::vector<char> buf(1 << 20);
    while (in) {
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      sum.update(buf.data(), static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) return std::string();
    return brdf::hex64(sum.value());
  }();
  return id;
}

std::optional<std::filesystem::path> default_plan_cache_folder() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "gantryd" / "plans";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "gantryd" / "plans";
  return std::nullopt;
}

}  // namespace gantry::daemon
