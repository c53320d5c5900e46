#pragma once
// Catch2 prints the project's enums by their JSON names in failure messages.
#include <string>

#include <catch2/catch.hpp>

#include "gantryd/formats/scan_state.h"

namespace Catch {
template <>
struct StringMaker<gantry::daemon::ScanState> {
  static std::string convert(gantry::daemon::ScanState s) { return gantry::daemon::state_name(s); }
};
}  // namespace Catch
