#pragma once
// Fault injection for the simulated gantry, from /simulation/faults in the config:
//   {"device": "light_az", "kind": "stall", "at": 3}        the 3rd start_move of axis light_az stalls
//   {"device": "camera", "kind": "dropped_frame", "probability": 0.05}   each grab, seeded
// Operations counted per device: start_move (axes), trigger (camera), state() (light).
// Kinds: axes: stall (stops part-way with a following-error alarm and loses its home), timeout (never
// arrives, reports moving until stopped), alarm (the drive refuses the move with an alarm), disconnect
// (every call fails until connect()), outage (the drive is gone for "duration_s" real seconds: every
// call, connect() included, fails; a drive rebooting); camera: dropped_frame, corrupt_frame, disconnect; light: failure
// (the lamp dies for good), flash (stray light: the output seen runs 100x high until the next state(): one sample's
// frames too bright, sim_light.h), disconnect.
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/rng.h"
#include "gantry/config.h"

namespace gantry::sim {

// The faults the simulation can inject, with their config names in one table (fault_name, kFaultNames).
enum class InjectedFault {
  none,
  stall, timeout, alarm, disconnect, outage,  // axes (disconnect: every device)
  dropped_frame, corrupt_frame,               // camera
  failure, flash,                             // light
};
const char* fault_name(InjectedFault f);
std::optional<InjectedFault> fault_from_name(const std::string& name);

struct FaultSpec {
  std::string device;
  InjectedFault kind = InjectedFault::none;
  long at = 0;               // 1-based operation count, 0 = not by count
  double probability = 0;    // per operation, when at == 0
  double duration_s = 0;     // outage: [real s]
};

class FaultPlan {
 public:
  FaultPlan() : rng_(1) {}
  // Reads /simulation/faults (may be absent); validates device names and kinds.
  FaultPlan(const GantryConfig& config, std::uint64_t seed);
  // Counts one operation of `device` and returns the fault that fires on it (none for none).
  InjectedFault next(const std::string& device);
  std::optional<FaultSpec> next_fault(const std::string& device);  // the same, with the whole spec
  void add(FaultSpec f);  // for tests building plans in code
  long injected() const { return injected_; }
  // Operations of `device` counted so far (the next one is number count(device) + 1).
  long count(const std::string& device);

 private:
  std::mutex mutex_;
  std::vector<FaultSpec> specs_;
  std::vector<std::pair<std::string, long>> counts_;
  brdf::Rng rng_;
  long injected_ = 0;
};

}  // namespace gantry::sim
