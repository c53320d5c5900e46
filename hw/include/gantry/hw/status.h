#pragma once
// Results of hardware calls: either success or a Fault saying what failed, on which device, and
// whether retrying can help. Drivers never throw for a device fault; they return it.
//
// The device rule: `Fault::device` is the device's name in the gantry config, exactly: the axis's
// /axes/N/name, "camera" or "light". The motion controller finds the axis to recover from the name in
// a fault (MotionController::index_of), so a driver that reports another name (its bus address, the
// controller's name) makes a recoverable fault unrecoverable. Faults that belong to no device (the
// planner refusing a move, the measurement finding no pixel) use the stage's own name ("planner",
// "measurement", "motion", "calibration"), which no axis may take (the config reader refuses them).
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace gantry::hw {

enum class FaultKind {
  timeout,           // no answer or not done in time
  disconnected,      // the link is gone; connect() again
  alarm,             // the device reports an alarm (drive fault, limit switch, following error, lamp)
  invalid_argument,  // the request is outside what the device accepts (value and bound in the message)
  not_ready,         // e.g. not homed, not connected, acquisition not started
  corrupt_data,      // a frame or reply failed its checks
  failed,            // anything else the device reports
  stopped,           // stopped on request (abort, emergency stop): never retried
};

const char* fault_name(FaultKind k);

struct Fault {
  FaultKind kind = FaultKind::failed;
  std::string device;
  std::string message;
  std::string describe() const { return device + ": " + fault_name(kind) + ": " + message; }
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Fault f) : fault_(std::move(f)) {}  // NOLINT: implicit so drivers can `return Fault{...}`
  bool ok() const { return !fault_; }
  explicit operator bool() const { return ok(); }
  const Fault& fault() const { return *fault_; }

 private:
  std::optional<Fault> fault_;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T v) : v_(std::move(v)) {}      // NOLINT
  Result(Fault f) : v_(std::move(f)) {}  // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const T* operator->() const { return &std::get<0>(v_); }
  const T& operator*() const { return std::get<0>(v_); }
  const Fault& fault() const { return std::get<1>(v_); }
  Status status() const { return ok() ? Status{} : Status{fault()}; }

 private:
  std::variant<T, Fault> v_;
};

// What a device says it is, for `gantryd check` and the report's provenance.
struct DeviceInfo {
  std::string vendor, model, serial, firmware;
  std::string link;  // how it is reached, e.g. "modbus tcp 127.0.0.1:502 slave 1"
};

inline const char* fault_name(FaultKind k) {
  switch (k) {
    case FaultKind::timeout: return "timeout";
    case FaultKind::disconnected: return "disconnected";
    case FaultKind::alarm: return "alarm";
    case FaultKind::invalid_argument: return "invalid argument";
    case FaultKind::not_ready: return "not ready";
    case FaultKind::corrupt_data: return "corrupt data";
    case FaultKind::failed: return "failed";
    case FaultKind::stopped: return "stopped";
  }
  return "?";
}

}  // namespace gantry::hw
