#pragma once
// Where a job's computing time goes: wall-clock seconds (std::chrono::steady_clock, not gantry time)
// per named stage ("plan.mask", "reconstruct", "truth.floor"), summed when a stage runs more than
// once. Each stage is logged as it ends (`-v`), and a scan's report.json lists them as compute_s, the
// one part of the report that differs from run to run (docs/benchmarks.md, "Where the main job's time
// goes"). Not thread-safe: one job, one thread.
#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace gantry::daemon {

class StageTimer {
 public:
  explicit StageTimer(std::string label = {}) : label_(std::move(label)) {}

  // Times from construction to destruction into `stage`.
  class Scope {
   public:
    Scope(StageTimer* timer, std::string stage);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    StageTimer* timer_;
    std::string stage_;
    std::chrono::steady_clock::time_point start_;
  };

  void add(const std::string& stage, double seconds);
  // Told as each stage begins (a job's progress names its step from it).
  void set_on_begin(std::function<void(const std::string& stage)> f) { on_begin_ = std::move(f); }
  void begin(const std::string& stage) const {
    if (on_begin_) on_begin_(stage);
  }
  // {"stage": seconds, ...}; stages() in the order they first ran.
  nlohmann::json json() const;
  const std::vector<std::pair<std::string, double>>& stages() const { return stages_; }

 private:
  std::string label_;
  std::vector<std::pair<std::string, double>> stages_;
  std::function<void(const std::string&)> on_begin_;
};

// A scope on `timer`, or nothing when it is null (callers that are not timed).
inline StageTimer::Scope timed(StageTimer* timer, std::string stage) { return StageTimer::Scope(timer, std::move(stage)); }

}  // namespace gantry::daemon
