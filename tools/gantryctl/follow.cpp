#include "follow.h"

#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <utility>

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

// The width of the terminal on stderr: its window size, else $COLUMNS, else 80.
int terminal_columns() {
  winsize w{};
  if (::ioctl(2, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  if (const char* c = std::getenv("COLUMNS"); c && std::atoi(c) > 0) return std::atoi(c);
  return 80;
}

// What Ctrl-C prints: made before the wait, written by the handler with write(2) alone.
char interrupt_text[512];
volatile sig_atomic_t interrupt_exit_code = kInterrupted;

extern "C" void on_interrupt(int) {
  [[maybe_unused]] const ssize_t n = ::write(2, interrupt_text, std::strlen(interrupt_text));
  ::_exit(interrupt_exit_code);
}

void say_on_interrupt(const std::string& id, int exit_code) {
  interrupt_exit_code = exit_code;
  std::snprintf(interrupt_text, sizeof interrupt_text,
                "\ngantryctl: stopped following; scan %s goes on in the service (`gantryctl watch %s` follows it again, "
                "`gantryctl abort` ends a running scan, `gantryctl cancel %s` a queued one)\n",
                id.c_str(), id.c_str(), id.c_str());
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
}

// A queued scan's place and, when the e-stop holds the queue, what lets it go: printed when it changes
// (the first place is the caller's to say, a hold always).
void say_queued(const nlohmann::json& rec, std::string* said) {
  std::string s = "scan " + rec.value("scan", std::string()) + " queued";
  if (const auto at = queue_position(rec)) s += " (position " + std::to_string(*at) + ")";
  const auto hold = queue_hold(rec);
  const bool held = hold.has_value();
  if (hold) s += "; held: " + *hold;
  if (s != *said && (!said->empty() || held)) std::fprintf(stderr, "%s\n", s.c_str());
  *said = s;
}

}  // namespace

std::optional<int> queue_position(const nlohmann::json& rec) {
  if (rec.is_object() && rec.contains("position") && rec["position"].is_number_integer()) return rec["position"].get<int>();
  return std::nullopt;
}

std::optional<std::string> queue_hold(const nlohmann::json& rec) {
  if (rec.is_object() && rec.contains("held") && rec["held"].is_string()) return rec["held"].get<std::string>();
  return std::nullopt;
}

std::string progress_line(const nlohmann::json& p, int columns) {
  const int done = p.value("samples_done", 0), total = std::max(1, p.value("samples_total", 1));
  const int width = std::clamp(columns / 5, 10, 24);
  const int fill = std::clamp(done * width / total, 0, width);
  std::string line = "[" + std::string(static_cast<std::size_t>(fill), '#') + std::string(static_cast<std::size_t>(width - fill), '-') + "]";
  char head[160];
  std::snprintf(head, sizeof head, " sample %d of %d  %-12s left %s", done, total, p.value("stage", std::string("?")).c_str(),
                clock_text(p.value("time_left_s", 0.0)).c_str());
  line += head;
  if (p.contains("step") && p["step"].is_string()) {
    line += "  (" + p["step"].get<std::string>();
    if (p.contains("step_left_s") && p["step_left_s"].is_number()) line += " " + clock_text(p["step_left_s"].get<double>());
    line += ")";
  }
  if (p.contains("pose") && p["pose"].is_object())
    for (const auto& [k, v] : p["pose"].items()) {
      char x[64];
      std::snprintf(x, sizeof x, " %s=%.1f", k.c_str(), v.is_number() ? v.get<double>() : 0.0);
      line += x;
    }
  const auto fits = static_cast<std::size_t>(std::max(columns - 1, 1));
  if (line.size() > fits) line.resize(fits);
  return line;
}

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

nlohmann::json wait_for_scan(ApiClient& api, const std::string& id, std::optional<std::uint64_t> after_seq, bool json,
                             int interrupt_exit, std::optional<nlohmann::json> first) {
  const bool tty = ::isatty(2);
  say_on_interrupt(id, interrupt_exit);
  std::string last_stage, said;
  int last_done = -1;
  bool drawn = false;
  while (true) {
    nlohmann::json rec = first ? *std::exchange(first, std::nullopt) : api.get("/api/v1/scans/" + id);
    const std::string state = rec.value("state", std::string());
    if (terminal(state)) {
      if (!json && tty && drawn) std::fprintf(stderr, "\n");
      ::signal(SIGINT, SIG_DFL);
      return rec;
    }
    if (!after_seq) after_seq = rec.value("event_seq", std::uint64_t{0});
    // A queued scan sends no events until it starts: its record is looked at each second.
    if (state == "queued") {
      if (!json) say_queued(rec, &said);
      std::this_thread::sleep_for(std::chrono::seconds(1));
      continue;
    }
    bool ended = false;
    const bool ok = api.follow("/api/v1/events?scan=" + id + "&after=" + std::to_string(*after_seq),
                               [&](const std::string& type, const nlohmann::json& d, std::uint64_t seq) {
                                 after_seq = std::max(*after_seq, seq);
                                 if (type == "scan") {
                                   ended = terminal(d.value("status", std::string()));
                                   return !ended;
                                 }
                                 if (type != "progress") return true;
                                 if (json) {
                                   std::printf("%s\n", nlohmann::json{{"progress", d}}.dump().c_str());
                                   std::fflush(stdout);
                                 } else if (d.value("stage", std::string()) != last_stage || d.value("samples_done", 0) != last_done || tty) {
                                   std::fprintf(stderr, "%s%s%s", tty ? "\r\033[K" : "", progress_line(d, tty ? terminal_columns() : 1000).c_str(),
                                                tty ? "" : "\n");
                                   std::fflush(stderr);
                                   drawn = true;
                                 }
                                 last_stage = d.value("stage", std::string());
                                 last_done = d.value("samples_done", 0);
                                 return true;
                               });
    if (!ended && !ok) std::this_thread::sleep_for(std::chrono::seconds(1));  // the stream broke: poll
  }
}

}  // namespace gantryctl
