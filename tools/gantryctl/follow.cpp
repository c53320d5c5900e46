#include "follow.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "gantryd/formats/scan_state.h"

namespace gantryctl {
namespace {

std::string clock_text(double s) {
  if (!(s >= 0)) s = 0;
  const long t = static_cast<long>(s + 0.5);
  char b[32];
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return b;
}

void bar(const nlohmann::json& p, bool tty) {
  const int done = p.value("samples_done", 0), total = std::max(1, p.value("samples_total", 1));
  constexpr int kWidth = 24;
  const int fill = done * kWidth / total;
  std::string b(static_cast<std::size_t>(fill), '#');
  b.append(static_cast<std::size_t>(kWidth - fill), '-');
  std::string pose;
  if (p.contains("pose") && p["pose"].is_object())
    for (const auto& [k, v] : p["pose"].items()) {
      char x[64];
      std::snprintf(x, sizeof x, " %s=%.1f", k.c_str(), v.is_number() ? v.get<double>() : 0.0);
      pose += x;
    }
  const std::string stage = p.value("stage", std::string("?"));
  std::fprintf(stderr, "%s[%s] sample %d of %d  %-12s left %s%s%s", tty ? "\r\033[K" : "", b.c_str(), done, total, stage.c_str(),
               clock_text(p.value("time_left_s", 0.0)).c_str(), pose.c_str(), tty ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace

bool terminal(const std::string& s) {
  const auto st = gantry::daemon::state_from_name(s);
  return st && gantry::daemon::is_final(*st);
}

int exit_for_status(const std::string& s) {
  const auto st = gantry::daemon::state_from_name(s);
  if (st == gantry::daemon::ScanState::complete) return kOk;
  if (st == gantry::daemon::ScanState::failed) return kFailure;
  return kStopped;
}

nlohmann::json wait_for_scan(ApiClient& api, const std::string& id, std::uint64_t after_seq, bool json) {
  const bool tty = ::isatty(2);
  std::string last_stage;
  int last_done = -1;
  while (true) {
    nlohmann::json rec = api.get("/api/v1/scans/" + id);
    if (terminal(rec.value("state", std::string()))) {
      if (!json && tty) std::fprintf(stderr, "\n");
      return rec;
    }
    bool ended = false;
    const bool ok = api.follow("/api/v1/events?scan=" + id + "&after=" + std::to_string(after_seq),
                               [&](const std::string& type, const nlohmann::json& d, std::uint64_t seq) {
                                 after_seq = std::max(after_seq, seq);
                                 if (type == "scan") {
                                   ended = terminal(d.value("status", std::string()));
                                   return !ended;
                                 }
                                 if (type != "progress") return true;
                                 if (json) {
                                   std::printf("%s\n", nlohmann::json{{"progress", d}}.dump().c_str());
                                   std::fflush(stdout);
                                 } else if (d.value("stage", std::string()) != last_stage || d.value("samples_done", 0) != last_done || tty) {
                                   bar(d, tty);
                                 }
                                 last_stage = d.value("stage", std::string());
                                 last_done = d.value("samples_done", 0);
                                 return true;
                               });
    if (!ended && !ok) std::this_thread::sleep_for(std::chrono::seconds(1));  // the stream broke: poll
  }
}

}  // namespace gantryctl
