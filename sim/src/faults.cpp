#include "sim/faults.h"

#include <initializer_list>
#include <utility>

namespace gantry::sim {
namespace {

constexpr std::pair<InjectedFault, const char*> kFaultNames[] = {
    {InjectedFault::stall, "stall"},
    {InjectedFault::timeout, "timeout"},
    {InjectedFault::alarm, "alarm"},
    {InjectedFault::disconnect, "disconnect"},
    {InjectedFault::outage, "outage"},
    {InjectedFault::dropped_frame, "dropped_frame"},
    {InjectedFault::corrupt_frame, "corrupt_frame"},
    {InjectedFault::failure, "failure"},
    {InjectedFault::flash, "flash"},
};

// The faults each kind of device takes, by name (ConfigNode::one_of's list).
std::vector<std::string> names_of(std::initializer_list<InjectedFault> faults) {
  std::vector<std::string> out;
  for (const auto f : faults) out.emplace_back(fault_name(f));
  return out;
}

}  // namespace

const char* fault_name(InjectedFault f) {
  for (const auto& [fault, name] : kFaultNames)
    if (fault == f) return name;
  return "none";
}

std::optional<InjectedFault> fault_from_name(const std::string& name) {
  for (const auto& [fault, n] : kFaultNames)
    if (name == n) return fault;
  return std::nullopt;
}

FaultPlan::FaultPlan(const GantryConfig& config, std::uint64_t seed) : rng_(seed ^ 0xFA017ull) {
  if (!config.raw.contains("simulation")) return;
  const ConfigNode sim(config.raw["simulation"], config.file, "/simulation");
  const auto list = sim.optional_child("faults");
  if (!list) return;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const ConfigNode f = list->at(i);
    f.only_keys({"device", "kind", "at", "probability", "duration_s"});
    FaultSpec s;
    s.device = f.string("device");
    const bool is_axis = config.axis_index(s.device) >= 0;
    using enum InjectedFault;
    std::vector<std::string> allowed;
    if (is_axis) allowed = names_of({stall, timeout, alarm, disconnect, outage});
    else if (s.device == "camera") allowed = names_of({dropped_frame, corrupt_frame, disconnect});
    else if (s.device == "light") allowed = names_of({failure, flash, disconnect});
    else f.fail("device", "must be an axis name, \"camera\" or \"light\"");
    s.kind = *fault_from_name(f.one_of("kind", f.string("kind"), allowed));
    if (f.has("at") == f.has("probability")) f.fail("", "give exactly one of \"at\" and \"probability\"");
    if (s.kind == outage) s.duration_s = f.range("duration_s", 1e-3, 600);
    else if (f.has("duration_s")) f.fail("duration_s", "belongs to kind \"outage\"");
    if (f.has("at")) {
      s.at = f.integer("at", 1, 1000000000);  // the operation count at which it strikes
    } else {
      s.probability = f.number("probability");
      f.above("probability", s.probability, 0);
      f.at_most("probability", s.probability, 1);
    }
    specs_.push_back(s);
  }
}

void FaultPlan::add(FaultSpec f) {
  std::lock_guard lock(mutex_);
  specs_.push_back(std::move(f));
}

long FaultPlan::count(const std::string& device) {
  std::lock_guard lock(mutex_);
  for (const auto& [d, c] : counts_)
    if (d == device) return c;
  return 0;
}

InjectedFault FaultPlan::next(const std::string& device) {
  const auto f = next_fault(device);
  return f ? f->kind : InjectedFault::none;
}

std::optional<FaultSpec> FaultPlan::next_fault(const std::string& device) {
  std::lock_guard lock(mutex_);
  long* count = nullptr;
  for (auto& [d, c] : counts_)
    if (d == device) count = &c;
  if (!count) count = &counts_.emplace_back(device, 0).second;
  ++*count;
  for (const auto& s : specs_) {
    if (s.device != device) continue;
    const bool fire = s.at > 0 ? s.at == *count : rng_.uniform() < s.probability;
    if (fire) {
      ++injected_;
      return s;
    }
  }
  return std::nullopt;
}

}  // namespace gantry::sim
