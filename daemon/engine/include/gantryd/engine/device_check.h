#pragma once
// `gantryd check`: connects every configured device, reads what it says it is and its state, the
// limits it holds itself (GRBL's $$) against the config, grabs one whole frame in the configured
// format with its stream counts, and gives a verdict per device. The first thing to run on a new gantry: a device that does not answer
// is named with the fault (link, timeout, refused), one that answers in alarm is flagged.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gantryd/engine/backends.h"

namespace gantry::daemon {

struct DeviceCheck {
  std::string device;    // config name
  std::string backend;   // backend type
  std::string identity;  // vendor, model, serial, firmware, link
  std::string state;     // position/homed/alarm, camera ranges, lamp state
  enum class Verdict { ok, attention, failed } verdict = Verdict::failed;
  std::string reason;    // for attention and failed
  nlohmann::json stream; // a camera's frame and stream counts after one whole frame (camera_stats_json)
};

const char* verdict_name(DeviceCheck::Verdict v);

// A camera's frame and stream counts as report.json, the service's status and check give them.
nlohmann::json camera_stats_json(const hw::CameraStats& s);

// Every device of `devices` (built from `config`), in config order: axes, camera, light.
std::vector<DeviceCheck> check_devices(const GantryConfig& config, Devices& devices);
nlohmann::json check_json(const std::vector<DeviceCheck>& checks);

}  // namespace gantry::daemon
