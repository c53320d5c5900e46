#include "gantryd/formats/scan_state.h"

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

const char* state_names() { return "queued, running, paused, complete, failed, aborted, stopped, interrupted, cancelled"; }

const char* stored_state_names() { return "queued, running, complete, failed, aborted, stopped, interrupted, cancelled"; }

}  // namespace gantry::daemon
