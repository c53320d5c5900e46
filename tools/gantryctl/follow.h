#pragma once
// Following a scan to its end: a live progress bar on stderr (sample k of n, the stage, the time left,
// the pose; one line that fits the terminal), or with --json one JSON object per progress event on
// stdout. A queued scan says its place, and why it waits when the e-stop holds the queue.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "api_client.h"

namespace gantryctl {

// Waits until scan `id` ends (events after `after_seq`, else after the record's own event_seq, and
// polling when the stream breaks); returns its record (GET /api/v1/scans/ID). `first`: the record
// just read by the caller, taken for the first look instead of reading it again. Ctrl-C meanwhile
// ends gantryctl with `interrupt_exit` and a sentence: the scan goes on, and `gantryctl watch ID`
// follows it.
nlohmann::json wait_for_scan(ApiClient& api, const std::string& id, std::optional<std::uint64_t> after_seq, bool json,
                             int interrupt_exit = kInterrupted, std::optional<nlohmann::json> first = std::nullopt);
// The exit code of a scan's final status: complete 0, failed 1, aborted/stopped/interrupted/cancelled 5.
int exit_for_status(const std::string& status);
bool terminal(const std::string& status);

// A scan record's place in the queue, and what holds the queue (a status's or a record's "held", set
// while the e-stop is latched); nullopt when absent.
std::optional<int> queue_position(const nlohmann::json& rec);
std::optional<std::string> queue_hold(const nlohmann::json& rec);

// The progress line for a terminal `columns` wide (at most columns - 1 characters, so that it never
// wraps): the bar, "sample k of n", the stage, the time left and as much of the pose as fits.
std::string progress_line(const nlohmann::json& progress, int columns);

}  // namespace gantryctl
