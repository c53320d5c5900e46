#include "sim/peers/light_peer.h"

#include <cstdio>
#include <cstdlib>

#include "pty_port.h"

namespace gantry::sim::peers {

LightPeer::LightPeer(std::string pty_path, std::shared_ptr<hw::Light> lamp) : path_(std::move(pty_path)), lamp_(std::move(lamp)) {
  lamp_->connect().ok();
}

LightPeer::~LightPeer() { stop(); }

void LightPeer::inject(Fault f, int count) {
  std::lock_guard lock(mutex_);
  faults_.emplace_back(f, count);
}

bool LightPeer::take(Fault f) {
  std::lock_guard lock(mutex_);
  for (auto it = faults_.begin(); it != faults_.end(); ++it)
    if (it->first == f) {
      if (--it->second <= 0) faults_.erase(it);
      return true;
    }
  return false;
}

std::string LightPeer::answer(const std::string& line) {
  if (line == "*IDN?") return "GANTRY-SIM,LED-200,SN0001,2.1";
  if (line == "OUT 1" || line == "OUT 0") {
    const auto s = lamp_->set_on(line == "OUT 1");
    if (!s) return s.fault().kind == hw::FaultKind::alarm ? "ERR 1 lamp open circuit" : "ERR 5 " + s.fault().message;
    return "OK";
  }
  if (line.rfind("LEVEL ", 0) == 0) {
    char* end = nullptr;
    const double p = std::strtod(line.c_str() + 6, &end);
    if (end == line.c_str() + 6 || *end != '\0' || !(p > 0 && p <= 100)) return "ERR 4 level out of range";
    return lamp_->set_intensity(p / 100) ? "OK" : "ERR 4 level out of range";
  }
  if (line == "STAT?") {
    const auto st = lamp_->state();
    if (!st) return "ERR 5 " + st.fault().message;
    char b[160];
    if (take(Fault::malformed_status))
      std::snprintf(b, sizeof b, "STAT OUT=%d LEVEL=%.1f", st->on ? 1 : 0, st->intensity * 100);
    else
      std::snprintf(b, sizeof b, "STAT OUT=%d LEVEL=%.1f ONTIME=%.1f FAULT=%d", st->on ? 1 : 0, st->intensity * 100, st->on_time_s,
                    st->lamp_ok ? 0 : 1);
    return b;
  }
  return "ERR 2 unknown command";
}

void LightPeer::start() {
  if (thread_.joinable()) return;
  auto port = std::make_shared<PtyPort>(path_);
  stop_ = false;
  thread_ = std::thread([this, port] {
    std::string rx;
    while (!stop_) {
      rx += port->read(5);
      std::size_t nl;
      while ((nl = rx.find('\n')) != std::string::npos) {
        std::string line = rx.substr(0, nl);
        rx.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (take(Fault::no_reply)) continue;
        const std::string a = answer(line);
        port->write((take(Fault::garbage_reply) ? std::string("\x7f~#LL") : a) + "\r\n");
      }
      if (rx.size() > 1024) rx.clear();
    }
  });
}

void LightPeer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace gantry::sim::peers
