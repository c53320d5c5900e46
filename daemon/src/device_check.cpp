#include "gantryd/device_check.h"

#include "gantry/camera_model.h"

#include <algorithm>
#include <cstdio>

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

DeviceCheck check_axis(const AxisConfig& cfg, hw::Axis& a) {
  DeviceCheck c{cfg.name, cfg.backend.type, "", "", DeviceCheck::Verdict::failed, ""};
  if (auto s = a.connect(); !s) return fail(c, s.fault()), c;
  auto info = a.info();
  if (!info) return fail(c, info.fault()), c;
  c.identity = identity(info.value());
  auto st = a.state();
  if (!st) return fail(c, st.fault()), c;
  c.state = fmt("at %.3f ", st->position) + cfg.unit() + (st->homed ? ", homed" : ", not homed") + (st->moving ? ", moving" : "");
  c.verdict = DeviceCheck::Verdict::ok;
  if (st->alarm) {
    c.verdict = DeviceCheck::Verdict::attention;
    c.reason = "alarm: " + st->alarm_text;
    c.state += ", ALARM " + st->alarm_text;
  }
  return c;
}

DeviceCheck check_camera(const CameraConfig& cfg, hw::Camera& cam) {
  DeviceCheck c{"camera", cfg.backend.type, "", "", DeviceCheck::Verdict::failed, ""};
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
  for (const auto& p : problems) c.reason += (c.reason.empty() ? "" : "; ") + p;
  if (!problems.empty()) c.verdict = DeviceCheck::Verdict::attention;
  return c;
}

DeviceCheck check_light(const LightConfig& cfg, hw::Light& light) {
  DeviceCheck c{"light", cfg.backend.type, "", "", DeviceCheck::Verdict::failed, ""};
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
  nlohmann::json a = nlohmann::json::array();
  bool all = true;
  for (const auto& c : checks) {
    all = all && c.verdict != DeviceCheck::Verdict::failed;
    a.push_back({{"device", c.device}, {"backend", c.backend}, {"identity", c.identity}, {"state", c.state},
                 {"verdict", verdict_name(c.verdict)}, {"reason", c.reason}});
  }
  return {{"devices", a}, {"all_answer", all}};
}

}  // namespace gantry::daemon
