#include "gantryd/formats/scan_state.h"

#include <string>
#include <utility>

namespace gantry::daemon {
namespace {

constexpr std::pair<ScanState, const char*> kStates[] = {
    {ScanState::queued, "queued"},         {ScanState::running, "running"},   {ScanState::paused, "paused"},
    {ScanState::complete, "complete"},     {ScanState::failed, "failed"},     {ScanState::aborted, "aborted"},
    {ScanState::stopped, "stopped"},       {ScanState::interrupted, "interrupted"}, {ScanState::cancelled, "cancelled"},
};

}  // namespace

const char* state_name(ScanState s) {
  for (const auto& [state, name] : kStates)
    if (state == s) return name;
  return "?";
}

std::optional<ScanState> state_from_name(std::string_view name) {
  for (const auto& [state, n] : kStates)
    if (name == n) return state;
  return std::nullopt;
}

bool is_final(ScanState s) { return s != ScanState::queued && s != ScanState::running && s != ScanState::paused; }

bool is_resumable(ScanState s) {
  return s == ScanState::interrupted || s == ScanState::aborted || s == ScanState::stopped || s == ScanState::failed;
}

std::optional<ScanState> stored_state_from_name(std::string_view name) {
  const auto s = state_from_name(name);
  return s == ScanState::paused ? std::nullopt : s;
}

namespace {

// The table's names, in its order, joined by ", " (paused left out when only stored states are asked).
std::string joined_names(bool stored_only) {
  std::string out;
  for (const auto& [state, name] : kStates)
    if (!(stored_only && state == ScanState::paused)) out.append(out.empty() ? "" : ", ").append(name);
  return out;
}

}  // namespace

const char* state_names() {
  static const std::string names = joined_names(false);
  return names.c_str();
}

const char* stored_state_names() {
  static const std::string names = joined_names(true);
  return names.c_str();
}

}  // namespace gantry::daemon
