#include "gantryd/engine/device_check.h"

#include "gantry/camera_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace gantry::daemon {
namespace {

std::string identity(const hw::DeviceInfo& i) {
  std::string s;
  for (const auto& part : {i.vendor, i.model, i.serial.empty() ? "" : "serial " + i.serial, i.firmware})
    if (!part.empty()) s += (s.empty() ? "" : ", ") + part;
  if (!i.link.empty()) s += " (" + i.link + ")";
  return s;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[300];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

void fail(DeviceCheck& c, const hw::Fault& f) {
  c.verdict = DeviceCheck::Verdict::failed;
  c.reason = f.describe();
}

// What the config asks of an axis that the device's own limit does not allow, with the exact setting
// to change (in the device's unit) or the config member to lower; nullopt when the device can do it.
std::optional<std::string> compare_limit(const AxisConfig& cfg, const hw::DeviceLimit& l) {
  using Q = hw::DeviceLimit::Quantity;
  const double eps = 1e-9;
  auto too_low = [&](double want, const char* what, const std::string& member, const char* unit) {
    return l.setting + " = " + fmt("%g", l.value * l.device_per_unit) + " " + l.device_unit + " allows " + fmt("%g", l.value) + " " +
           unit + "; " + cfg.pointer + "/" + member + " asks " + fmt("%g", want) + " " + unit + ": set " + l.setting + " to at least " +
           fmt("%g", want * l.device_per_unit) + " " + l.device_unit + " (" + what + "), or lower " + member;
  };
  const std::string u = cfg.unit();
  switch (l.quantity) {
    case Q::max_velocity:
      if (l.value < cfg.max_velocity * (1 - eps)) return too_low(cfg.max_velocity, "max rate", "max_velocity", (u + "/s").c_str());
      break;
    case Q::acceleration:
      if (l.value < cfg.acceleration * (1 - eps)) return too_low(cfg.acceleration, "acceleration", "acceleration", (u + "/s^2").c_str());
      break;
    case Q::travel:
      if (l.value < (cfg.max - cfg.min) * (1 - eps))
        return too_low(cfg.max - cfg.min, "max travel", "limits", u.c_str());
      break;
    case Q::homing_enabled:
      if (l.value == 0) return l.setting + " = 0: the homing cycle is disabled on the device, and every scan homes first: set " + l.setting + " to 1";
      break;
    case Q::home_position:
      if (std::abs(l.value - cfg.home_position) > cfg.tolerance)
        return "homing leaves the axis at " + l.device_value + ", which the config reads as " + fmt("%g", l.value) + " " + u + ", not " +
               cfg.pointer + "/home/position " + fmt("%g", cfg.home_position) + " " + u + ": set " + cfg.pointer + "/" + l.remedy;
      break;
    case Q::home_direction:
      if (l.value * cfg.home_direction < 0)
        return l.device_value + ", which is " + (l.value > 0 ? "positive" : "negative") + " on the axis, but " + cfg.pointer +
               "/home/direction is " + (cfg.home_direction > 0 ? "positive" : "negative") + ": " + l.remedy + ", or change the direction";
      break;
  }
  return std::nullopt;
}

DeviceCheck check_axis(const AxisConfig& cfg, hw::Axis& a) {
  DeviceCheck c{cfg.name, cfg.backend.type, "", "", DeviceCheck::Verdict::failed, "", {}};
  if (auto s = a.connect(); !s) return fail(c, s.fault()), c;
  auto info = a.info();
  if (!info) return fail(c, info.fault()), c;
  c.identity = identity(info.value());
  auto st = a.state();
  if (!st) return fail(c, st.fault()), c;
  c.state = fmt("at %.3f ", st->position) + cfg.unit() + (st->homed ? ", homed" : ", not homed") + (st->moving ? ", moving" : "");
  c.verdict = DeviceCheck::Verdict::ok;
  std::vector<std::string> problems;
  if (st->alarm) {
    problems.push_back("alarm: " + st->alarm_text);
    c.state += ", ALARM " + st->alarm_text;
  }
  auto limits = a.device_limits();
  if (!limits) return fail(c, limits.fault()), c;
  for (const auto& l : *limits) {
    if (auto p = compare_limit(cfg, l)) problems.push_back(*p);
    if (l.quantity == hw::DeviceLimit::Quantity::home_position || l.quantity == hw::DeviceLimit::Quantity::home_direction) continue;
    c.state += ", " + l.setting + "=" + fmt("%g", l.value * l.device_per_unit) + (l.device_unit.empty() ? "" : " " + l.device_unit);
  }
  for (const auto& p : problems) c.reason += (c.reason.empty() ? "" : "; ") + p;
  if (!problems.empty()) c.verdict = DeviceCheck::Verdict::attention;
  return c;
}

DeviceCheck check_camera(const CameraConfig& cfg, hw::Camera& cam) {
  DeviceCheck c{"camera", cfg.backend.type, "", "", DeviceCheck::Verdict::failed, "", {}};
  if (auto s = cam.connect(); !s) return fail(c, s.fault()), c;
  auto info = cam.info();
  if (!info) return fail(c, info.fault()), c;
  c.identity = identity(info.value());
  auto l = cam.limits();
  if (!l) return fail(c, l.fault()), c;
  std::string formats;
  for (const auto f : l->formats) {
    if (!formats.empty()) formats += ' ';
    formats += hw::pixel_format_name(f);
  }
  c.state = fmt("%.0fx%.0f px, exposure %g..%g us", l->width_px, l->height_px, l->exposure_min_us, l->exposure_max_us);
  c.state += fmt(", gain %g..%g dB, ", l->gain_min_db, l->gain_max_db);
  c.state += formats.empty() ? std::string("no raw formats") : formats;
  c.verdict = DeviceCheck::Verdict::ok;
  const auto want = pixel_format_of(cfg);
  std::vector<std::string> problems;
  if (std::find(l->formats.begin(), l->formats.end(), want) == l->formats.end())
    problems.push_back(std::string("does not offer the configured ") + hw::pixel_format_name(want));
  if (l->width_px < cfg.width_px || l->height_px < cfg.height_px)
    problems.push_back(fmt("sensor %.0fx%.0f smaller than the configured %.0fx%.0f", l->width_px, l->height_px, cfg.width_px, cfg.height_px));
  if (cfg.exposure_min_us < l->exposure_min_us || cfg.exposure_max_us > l->exposure_max_us)
    problems.push_back(fmt("configured exposure %g..%g us beyond the camera's", cfg.exposure_min_us, cfg.exposure_max_us));
  if (problems.empty()) {
    // One whole frame in the configured format, as a scan takes its full-sensor dark frames: the
    // stream as the network really carries it (packets lost, resent, the negotiated packet size).
    const hw::Region full{0, 0, cfg.width_px, cfg.height_px};
    const double exposure_us = std::clamp(1000.0, std::max(cfg.exposure_min_us, l->exposure_min_us), std::min(cfg.exposure_max_us, l->exposure_max_us));
    hw::Status s = cam.set_pixel_format(want);
    if (s) s = cam.set_region(full);
    if (s) s = cam.set_exposure_us(exposure_us);
    if (s) s = cam.trigger();
    if (s) {
      const auto f = cam.grab(5);
      if (!f) s = f.fault();
    }
    if (auto st = cam.stats()) {
      c.stream = camera_stats_json(*st);
      c.state += fmt(", one %.0fx%.0f frame: ", cfg.width_px, cfg.height_px) + std::to_string(st->packets_received) + " packets, " +
                 std::to_string(st->packets_missing) + " missing, " + std::to_string(st->packets_resent) + " resent, packet size " +
                 std::to_string(st->packet_size) + " B" + (st->resend_supported ? "" : ", no packet resend (the camera offers none)");
    }
    if (!s) problems.push_back("a whole frame in " + std::string(hw::pixel_format_name(want)) + " failed: " + s.fault().message);
  }
  for (const auto& p : problems) c.reason += (c.reason.empty() ? "" : "; ") + p;
  if (!problems.empty()) c.verdict = DeviceCheck::Verdict::attention;
  return c;
}

DeviceCheck check_light(const LightConfig& cfg, hw::Light& light) {
  DeviceCheck c{"light", cfg.backend.type, "", "", DeviceCheck::Verdict::failed, "", {}};
  if (auto s = light.connect(); !s) return fail(c, s.fault()), c;
  auto info = light.info();
  if (!info) return fail(c, info.fault()), c;
  c.identity = identity(info.value());
  auto st = light.state();
  if (!st) return fail(c, st.fault()), c;
  c.state = std::string(st->on ? "on" : "off") + fmt(", level %.0f %%", st->intensity * 100) +
            (st->on ? fmt(", on for %.0f s", st->on_time_s) : "") + (st->lamp_ok ? ", lamp ok" : ", LAMP FAULT " + st->fault_text);
  c.verdict = st->lamp_ok ? DeviceCheck::Verdict::ok : DeviceCheck::Verdict::attention;
  if (!st->lamp_ok) c.reason = "lamp: " + st->fault_text;
  return c;
}

}  // namespace

nlohmann::json camera_stats_json(const hw::CameraStats& s) {
  return {{"frames", s.frames},
          {"dropped", s.dropped},
          {"incomplete", s.incomplete},
          {"retriggered", s.retried},
          {"packets_received", s.packets_received},
          {"packets_missing", s.packets_missing},
          {"resend_requests", s.resend_requests},
          {"packets_resent", s.packets_resent},
          {"resend_supported", s.resend_supported},
          {"packet_resend", s.packet_resend},
          {"packet_size", s.packet_size},
          {"socket_buffer_bytes", s.socket_buffer_bytes}};
}

const char* verdict_name(DeviceCheck::Verdict v) {
  switch (v) {
    case DeviceCheck::Verdict::ok: return "ok";
    case DeviceCheck::Verdict::attention: return "attention";
    case DeviceCheck::Verdict::failed: return "FAILED";
  }
  return "?";
}

std::vector<DeviceCheck> check_devices(const GantryConfig& g, Devices& d) {
  std::vector<DeviceCheck> out;
  for (std::size_t i = 0; i < g.axes.size(); ++i) out.push_back(check_axis(g.axes[i], *d.axes[i]));
  out.push_back(check_camera(g.camera, *d.camera));
  out.push_back(check_light(g.light, *d.light));
  return out;
}

nlohmann::json check_json(const std::vector<DeviceCheck>& checks) {
  nlohmann::json a = nlohmann::json::array(), attention = nlohmann::json::array();
  bool all = true;
  for (const auto& c : checks) {
    all = all && c.verdict != DeviceCheck::Verdict::failed;
    if (c.verdict == DeviceCheck::Verdict::attention) attention.push_back(c.device);
    a.push_back({{"device", c.device}, {"backend", c.backend}, {"identity", c.identity}, {"state", c.state},
                 {"verdict", verdict_name(c.verdict)}, {"reason", c.reason}});
    if (!c.stream.is_null()) a.back()["stream"] = c.stream;
  }
  return {{"devices", a}, {"all_answer", all}, {"attention", attention}};
}

}  // namespace gantry::daemon
