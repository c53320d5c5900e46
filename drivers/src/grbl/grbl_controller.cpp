#include "grbl_controller.h"
#include "../text.h"

#include <chrono>
#include <thread>

#include "gantry/hw/clock.h"

namespace gantry::drivers {
namespace {

constexpr char kSoftReset = 0x18;

}  // namespace

GrblController::GrblController(const GrblOptions& o, std::string name)
    : o_(o), name_(std::move(name)), link_(make_serial_link(o.serial, name_)), reader_(std::make_unique<LineReader>(*link_)) {}

hw::Fault GrblController::fault(hw::FaultKind k, const std::string& device, const std::string& m) const {
  const bool has_link = m.find(link_->describe()) != std::string::npos;  // link faults name it already
  return {k, device, m + " (GRBL " + name_ + (has_link ? "" : ", " + link_->describe()) + ")"};
}

std::string GrblController::describe() const { return "GRBL " + name_ + " on " + link_->describe(); }

int GrblController::in_flight() const {
  int n = 0;
  for (const auto& l : pending_) n += static_cast<int>(l.text.size()) + 1;
  return n;
}

void GrblController::process(const std::string& line) {
  if (line.empty()) return;
  if (line == "ok") {
    if (pending_.empty()) return;
    const Line done = pending_.front();
    pending_.pop_front();
    if (done.homing) {
      alarm_.reset();
      locked_ = false;
      const auto p = done.text.find_first_of("XYZABC", 2);
      if (p == std::string::npos) {
        for (auto& [k, v] : homed_) v = true;
        for (const char c : std::string("XYZABC")) homed_[c] = true;
      } else {
        homed_[done.text[p]] = true;
      }
    }
    return;
  }
  if (const auto e = grbl::parse_code(line, "error:")) {
    if (pending_.empty()) return;
    const Line done = pending_.front();
    pending_.pop_front();
    errors_[done.owner] = line + " (" + grbl::error_text(*e) + ") in reply to \"" + done.text + "\"";
    return;
  }
  if (const auto a = grbl::parse_code(line, "ALARM:")) {
    alarm_ = *a;
    for (auto& [k, v] : homed_) v = false;
    for (const auto& l : pending_) errors_[l.owner] = "\"" + l.text + "\" aborted by " + line;
    pending_.clear();
    return;
  }
  if (line.front() == '<') {
    std::string why;
    std::array<double, 6> wco{};
    if (auto s = grbl::parse_status(line, &why, wco_, &wco)) {
      wco_ = wco;
      last_status_ = s;
      bad_status_.clear();
    } else {
      bad_status_ = why;
    }
    return;
  }
  if (line.rfind("Grbl ", 0) == 0) {  // the controller was reset: lines not yet answered are lost
    banner_ = line;
    banner_seen_ = true;
    for (const auto& l : pending_) errors_[l.owner] = "\"" + l.text + "\" lost in a controller reset";
    pending_.clear();
    return;
  }
  if (line.front() == '[') {
    if (line.find("'$H'|'$X' to unlock") != std::string::npos) locked_ = true;
    if (line.rfind("[VER:", 0) == 0) banner_ = "Grbl " + line.substr(5, line.find(':', 5) - 5);
    if (line.rfind("[OPT:", 0) == 0) {
      options_ = line.substr(5, line.find_first_of(",]", 5) - 5);
      options_seen_ = true;
    }
    return;
  }
  if (const auto setting = grbl::parse_setting(line)) {  // a line of $$
    settings_[setting->first] = setting->second;
    return;
  }
  ++garbage_;
}

hw::Status GrblController::write_locked(const std::string& bytes, const std::string& device) {
  if (auto s = link_->write(bytes, o_.reply_timeout_s); !s) return fault(s.fault().kind, device, s.fault().message);
  return {};
}

hw::Status GrblController::pump_locked(double timeout_s, const std::string& device) {
  auto line = reader_->read_line(timeout_s);
  if (!line) {
    if (line.fault().kind == hw::FaultKind::timeout) return {};
    if (line.fault().kind == hw::FaultKind::corrupt_data) {
      ++garbage_;
      return {};
    }
    return fault(line.fault().kind, device, line.fault().message);
  }
  process(line.value());
  while (reader_->has_line()) {
    auto more = reader_->read_line(0);
    if (!more) break;
    process(more.value());
  }
  return {};
}

hw::Status GrblController::soft_reset_locked(const std::string& device) {
  banner_seen_ = false;
  reader_->clear();
  if (auto s = write_locked(std::string(1, kSoftReset), device); !s) return s;
  const double end = hw::steady_now_s() + o_.reset_timeout_s;
  while (!banner_seen_) {
    if (hw::steady_now_s() > end) return fault(hw::FaultKind::timeout, device, "no start-up banner within " + shortest(o_.reset_timeout_s) + " s of a soft reset");
    if (auto s = pump_locked(0.05, device); !s) return s;
  }
  if (banner_.rfind("Grbl 1.1", 0) != 0) return fault(hw::FaultKind::failed, device, "not GRBL 1.1: \"" + banner_ + "\"");
  pending_.clear();
  // The messages that follow the banner ("[MSG:'$H'|'$X' to unlock]") come within a moment.
  pump_locked(0.05, device).ok();
  return {};
}

hw::Status GrblController::open_locked(const std::string& device) {
  if (auto s = link_->open(); !s) return fault(s.fault().kind, device, s.fault().message);
  reader_->clear();
  pending_.clear();
  // The link's open flushed what the controller said before; a start-up banner that comes later (a
  // board reset by the port's opening boots for a second or two) is read and set aside whenever it
  // arrives (process()). A controller that answers '?' keeps its state (a reset would lose a
  // position mid-move); one still booting misses it and is soft reset.
  if (auto st = !status_locked(device) ? soft_reset_locked(device) : hw::Status{}; !st) return st;
  // The build options say how it homes; a busy controller is asked again before the first homing.
  if (!options_seen_) query_locked("$I", device).ok();
  return {};
}

hw::Status GrblController::connect(const std::string& device) {
  std::lock_guard lock(mutex_);
  if (link_->is_open()) {
    if (auto st = status_locked(device); st) return {};
  }
  return open_locked(device);
}

hw::Result<grbl::StatusReport> GrblController::status_locked(const std::string& device) {
  if (!link_->is_open()) return fault(hw::FaultKind::disconnected, device, "not connected");
  last_status_.reset();
  bad_status_.clear();
  if (auto s = write_locked("?", device); !s) return s.fault();
  const double end = hw::steady_now_s() + o_.reply_timeout_s;
  while (!last_status_) {
    if (!bad_status_.empty()) return fault(hw::FaultKind::corrupt_data, device, "malformed reply: " + bad_status_);
    const double left = end - hw::steady_now_s();
    if (left <= 0) return fault(hw::FaultKind::disconnected, device, "no status report within " + shortest(o_.reply_timeout_s) + " s");
    if (auto s = pump_locked(left, device); !s) return s.fault();
  }
  return *last_status_;
}

hw::Result<grbl::StatusReport> GrblController::status(const std::string& device) {
  std::lock_guard lock(mutex_);
  return status_locked(device);
}

hw::Status GrblController::send(const std::string& line, char owner, bool homing, const std::string& device) {
  std::lock_guard lock(mutex_);
  if (!link_->is_open()) return fault(hw::FaultKind::disconnected, device, "not connected");
  const int need = static_cast<int>(line.size()) + 1;
  if (need > o_.rx_buffer_bytes) return fault(hw::FaultKind::invalid_argument, device, "line longer than the receive buffer: " + line);
  const double end = hw::steady_now_s() + o_.reply_timeout_s;
  while (in_flight() + need > o_.rx_buffer_bytes) {
    if (hw::steady_now_s() > end)
      return fault(hw::FaultKind::timeout, device, "the controller's buffer stays full (" + std::to_string(in_flight()) + " bytes unanswered)");
    if (auto s = pump_locked(0.01, device); !s) return s;
  }
  errors_.erase(owner);
  if (auto s = write_locked(line + "\n", device); !s) return s;
  pending_.push_back({line, owner, homing});
  if (homing) homed_[owner] = false;
  return {};
}

hw::Status GrblController::pump(double timeout_s, const std::string& device) {
  std::lock_guard lock(mutex_);
  return pump_locked(timeout_s, device);
}

bool GrblController::pending(char owner) {
  std::lock_guard lock(mutex_);
  for (const auto& l : pending_)
    if (l.owner == owner) return true;
  return false;
}

std::optional<std::string> GrblController::take_error(char owner) {
  std::lock_guard lock(mutex_);
  const auto it = errors_.find(owner);
  if (it == errors_.end()) return std::nullopt;
  std::string e = it->second;
  errors_.erase(it);
  return e;
}

std::optional<int> GrblController::alarm() {
  std::lock_guard lock(mutex_);
  return alarm_;
}

bool GrblController::locked() {
  std::lock_guard lock(mutex_);
  return locked_;
}

bool GrblController::homed(char letter) {
  std::lock_guard lock(mutex_);
  const auto it = homed_.find(letter);
  return it != homed_.end() && it->second;
}

hw::Status GrblController::feed_hold_and_reset(const std::string& device) {
  std::lock_guard lock(mutex_);
  auto st = status_locked(device);
  if (!st) return st.status();
  if (st->state == grbl::State::idle && pending_.empty()) return {};
  if (st->state == grbl::State::run || st->state == grbl::State::jog || st->state == grbl::State::hold) {
    if (auto s = write_locked("!", device); !s) return s;
    // Wait for the hold to complete (Hold:0): a reset then keeps the machine position.
    const double end = hw::steady_now_s() + o_.reset_timeout_s;
    while (true) {
      st = status_locked(device);
      if (!st) return st.status();
      if ((st->state == grbl::State::hold && st->substate == 0) || st->state == grbl::State::idle) break;
      if (hw::steady_now_s() > end) return fault(hw::FaultKind::timeout, device, "feed hold not complete within " + shortest(o_.reset_timeout_s) + " s");
      std::this_thread::sleep_for(std::chrono::duration<double>(o_.poll_interval_s));
    }
  }
  return soft_reset_locked(device);
}

hw::Status GrblController::unlock(const std::string& device) {
  std::lock_guard lock(mutex_);
  if (auto s = soft_reset_locked(device); !s) return s;
  if (auto s = query_locked("$X", device); !s) {
    if (s.fault().kind == hw::FaultKind::failed) return fault(hw::FaultKind::alarm, device, "unlock refused: " + s.fault().message);
    return s;
  }
  alarm_.reset();
  locked_ = false;
  for (auto& [k, v] : homed_) v = false;
  return {};
}

hw::Status GrblController::query_locked(const std::string& line, const std::string& device) {
  if (!link_->is_open()) return fault(hw::FaultKind::disconnected, device, "not connected");
  if (!pending_.empty()) return fault(hw::FaultKind::not_ready, device, "lines still unanswered; " + line + " waits until idle");
  if (auto s = write_locked(line + "\n", device); !s) return s;
  pending_.push_back({line, '\0', false});
  const double end = hw::steady_now_s() + o_.reply_timeout_s;
  while (!pending_.empty()) {
    if (hw::steady_now_s() > end) return fault(hw::FaultKind::timeout, device, "no reply to " + line);
    if (auto s = pump_locked(0.05, device); !s) return s;
  }
  if (auto e = errors_.find('\0'); e != errors_.end()) {
    const std::string m = e->second;
    errors_.erase(e);
    return fault(hw::FaultKind::failed, device, m);
  }
  return {};
}

hw::Result<std::string> GrblController::build_info(const std::string& device) {
  std::lock_guard lock(mutex_);
  banner_.clear();
  if (auto s = query_locked("$I", device); !s) return s.fault();
  return banner_.empty() ? std::string("GRBL (no build info)") : banner_;
}

std::string GrblController::build_options() {
  std::lock_guard lock(mutex_);
  return options_;
}

hw::Result<std::string> GrblController::homing_line(char letter, const std::string& device) {
  std::lock_guard lock(mutex_);
  if (!options_seen_)
    if (auto s = query_locked("$I", device); !s) return s.fault();
  const bool single = options_.find('H') != std::string::npos;
  const std::string& c = o_.homing_command;
  if (c == "$H") return std::string("$H");
  if (c == "auto") return single ? "$H" + std::string(1, letter) : std::string("$H");
  if (!single)
    return fault(hw::FaultKind::invalid_argument, device,
                 "homing_command \"" + c + "\" needs single-axis homing, which this GRBL build lacks ([OPT:" + options_ +
                     "] has no H); set /controllers/" + name_ + "/homing_command to \"auto\" or \"$H\"");
  const auto p = c.find("{axis}");
  return p == std::string::npos ? c : c.substr(0, p) + letter + c.substr(p + 6);
}

hw::Result<std::map<int, double>> GrblController::settings(const std::string& device) {
  std::lock_guard lock(mutex_);
  settings_.clear();
  if (auto s = query_locked("$$", device); !s) return s.fault();
  return settings_;
}

long GrblController::garbage_lines() {
  std::lock_guard lock(mutex_);
  return garbage_;
}

std::shared_ptr<GrblController> make_grbl_controller(const GrblOptions& options, std::string name) {
  return std::make_shared<GrblController>(options, std::move(name));
}

}  // namespace gantry::drivers
