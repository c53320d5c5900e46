#pragma once
// Wall-clock time as the project writes it: UTC, ISO 8601 to the second ("2026-12-17T17:18:26Z").
#include <string>

namespace brdf {

std::string utc_now_iso();

}  // namespace brdf
