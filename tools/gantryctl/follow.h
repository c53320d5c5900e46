#pragma once
// Following a scan to its end: a live progress bar on stderr (sample k of n, the pose, the time left),
// or with --json one JSON object per progress event on stdout.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "api_client.h"

namespace gantryctl {

// Waits until scan `id` ends (events after `after_seq`, and polling when the stream breaks); returns
// its record (GET /api/v1/scans/ID).
nlohmann::json wait_for_scan(ApiClient& api, const std::string& id, std::uint64_t after_seq, bool json);
// The exit code of a scan's final status: complete 0, failed 1, aborted/stopped/interrupted/cancelled 5.
int exit_for_status(const std::string& status);
bool terminal(const std::string& status);

}  // namespace gantryctl
