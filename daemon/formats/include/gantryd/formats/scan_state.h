#pragma once
// The states of a scan, as history.sqlite, report.json, the API and gantryctl name them (one table,
// scan_state.cpp). A scan is queued, then running (paused while held), then ends in one of the final
// states; interrupted, aborted, stopped and failed scans resume.
#include <optional>
#include <string_view>

namespace gantry::daemon {

enum class ScanState {
  queued,
  running,
  paused,       // live only: a running scan held after its current sample (never stored)
  complete,
  failed,       // a fault recovery could not clear, or an error
  aborted,      // the operator's abort
  stopped,      // an emergency stop
  interrupted,  // the service ended (SIGTERM, a crash found at start-up)
  cancelled,    // removed from the queue before it started
};

const char* state_name(ScanState s);
std::optional<ScanState> state_from_name(std::string_view name);
bool is_final(ScanState s);      // complete .. cancelled
bool is_resumable(ScanState s);  // interrupted, aborted, stopped, failed
// Every name, in the table's order ("queued, running, ..."), for messages.
const char* state_names();
// The states history keeps (every one but paused, which is live only): history's status filter.
std::optional<ScanState> stored_state_from_name(std::string_view name);
const char* stored_state_names();

}  // namespace gantry::daemon
