// `gantryd soak`: back-to-back simulated scans through the real service and its HTTP API while
// several clients poll the status and one follows the event stream; reports whether every scan
// completed, memory and file descriptors (first against last scans) and the API's latency under that
// load (docs/benchmarks.md).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "brdf/dirs_file.h"
#include "commands.h"
#include "gantryd/engine/dry_run.h"
#include "gantryd/formats/scan_state.h"
#include "gantryd/service/http_api.h"
#include "gantryd/service/service.h"
// Last: its system headers define macros (resolv.h's _res) that Eigen's headers use as names.
#include <httplib.h>

namespace gantry::daemon::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double rss_mb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1 << 20);
}

int open_fds() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd")) ++n;
  return n - 1;  // the iterator's own
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

template <class T>
double mean_of(const std::vector<T>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t i = from; i < to; ++i) s += static_cast<double>(v[i]);
  return to > from ? s / static_cast<double>(to - from) : 0;
}

struct SoakArgs {
  std::string config, model, data, json;
  int scans = 200, samples = 5, clients = 4;
  bool keep = false;
};

// The load beside the scans: `clients` threads polling the status every 50 ms, one following the
// event stream, until stop().
class Load {
 public:
  Load(int port, int clients) {
    for (int c = 0; c < clients; ++c) threads_.emplace_back([this, port] { poll(port); });
    threads_.emplace_back([this, port] { follow(port); });
  }
  ~Load() { stop(); }
  void stop() {
    done_ = true;
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }
  std::vector<double> latency_ms;  // after stop()
  std::atomic<long> polls{0}, poll_errors{0}, events{0};

 private:
  void poll(int port) {
    httplib::Client cli("127.0.0.1", port);
    cli.set_read_timeout(10, 0);
    std::vector<double> mine;
    while (!done_) {
      const auto t0 = Clock::now();
      auto r = cli.Get("/api/v1/status");
      mine.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      ++polls;
      if (!r || r->status != 200) ++poll_errors;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::lock_guard lock(m_);
    latency_ms.insert(latency_ms.end(), mine.begin(), mine.end());
  }
  void follow(int port) {
    while (!done_) {
      httplib::Client cli("127.0.0.1", port);
      cli.set_read_timeout(10, 0);
      cli.Get("/api/v1/events", [&](const char* d, std::size_t n) {
        for (std::size_t i = 0; i + 6 < n; ++i)
          if (std::equal(d + i, d + i + 7, "event: ")) ++events;
        return !done_;
      });
    }
  }
  std::atomic<bool> done_{false};
  std::mutex m_;
  std::vector<std::thread> threads_;
};

struct ScanRuns {
  int complete = 0;
  std::vector<std::string> not_complete;  // "ID STATE"
  std::vector<double> rss_mb;             // after each scan
  std::vector<int> fds;
  double wall_s = 0;
};

// Submits the scans one after another through the API, each followed until it ends.
ScanRuns run_scans(const SoakArgs& a, int port, const fs::path& data) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(30, 0);
  ScanRuns out;
  const auto start = Clock::now();
  for (int i = 0; i < a.scans; ++i) {
    const nlohmann::json body = {{"name", "soak " + std::to_string(i)}, {"samples", a.samples}, {"restarts", 3}};
    auto r = cli.Post("/api/v1/scans", body.dump(), "application/json");
    if (!r || r->status != 202) throw std::runtime_error("soak: submitting scan " + std::to_string(i) + " failed" + (r ? ": " + r->body : ""));
    const std::string id = nlohmann::json::parse(r->body)["scan"].get<std::string>();
    std::string state;
    while (true) {
      auto s = cli.Get("/api/v1/scans/" + id);
      if (s && s->status == 200) {
        state = nlohmann::json::parse(s->body).value("state", std::string());
        if (const auto st = state_from_name(state); st && is_final(*st)) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (state_from_name(state) == ScanState::complete) ++out.complete;
    else out.not_complete.push_back(id + " " + state);
    if (!a.keep) fs::remove_all(data / "scans" / id);
    out.rss_mb.push_back(rss_mb());
    out.fds.push_back(open_fds());
    if ((i + 1) % 20 == 0) std::fprintf(stderr, "soak: %d of %d scans, RSS %.1f MB, %d fds\n", i + 1, a.scans, out.rss_mb.back(), out.fds.back());
  }
  out.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

// The figures; memory and descriptors as the mean of the first against the last (up to) 20 scans.
nlohmann::json soak_figures(const SoakArgs& a, const ScanRuns& s, const Load& l) {
  const auto& rss = s.rss_mb;
  const auto& fds = s.fds;
  const std::size_t w = std::min<std::size_t>(20, rss.size());
  return {{"scans", a.scans},
          {"samples", a.samples},
          {"complete", s.complete},
          {"not_complete", s.not_complete},
          {"wall_s", s.wall_s},
          {"clients", a.clients},
          {"status_polls", l.polls.load()},
          {"status_errors", l.poll_errors.load()},
          {"events_received", l.events.load()},
          {"latency_ms", {{"median", percentile(l.latency_ms, 0.5)}, {"p99", percentile(l.latency_ms, 0.99)}, {"max", percentile(l.latency_ms, 1.0)}}},
          {"rss_mb", {{"first", mean_of(rss, 0, w)}, {"last", mean_of(rss, rss.size() - w, rss.size())}}},
          {"fds", {{"first", mean_of(fds, 0, w)}, {"last", mean_of(fds, fds.size() - w, fds.size())}}}};
}

int run_soak(const SoakArgs& a) {
  const bool temp = a.data.empty();
  fs::path data = a.data;
  if (temp) {
    char tmpl[] = "/tmp/gantry-soak-XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary data folder");
    data = tmpl;
  }
  ServiceOptions so;
  so.config = a.config;
  so.model = a.model.empty() ? default_model_path() : fs::path(a.model);
  so.data = data;
  so.max_queue = 4;
  auto service = std::make_unique<Service>(so);
  if (!service->status()["gantry"]["simulated"].get<bool>()) throw brdf::InputError("--config " + a.config + ": soak runs on a simulated gantry only");
  ApiOptions ao;
  ao.host = "127.0.0.1";
  ao.port = 0;
  ApiServer api(ao);
  api.attach(*service);
  Load load(api.port(), a.clients);
  const ScanRuns runs = run_scans(a, api.port(), data);
  load.stop();
  api.stop();
  service.reset();
  if (temp) fs::remove_all(data);

  const nlohmann::json out = soak_figures(a, runs, load);
  std::printf("soak: %d of %d scans complete in %.0f s; status polls %ld (errors %ld), latency median %.2f ms, p99 %.2f ms; "
              "events %ld; RSS %.1f -> %.1f MB, fds %.1f -> %.1f (first vs last %zu scans)\n",
              runs.complete, a.scans, runs.wall_s, load.polls.load(), load.poll_errors.load(), out["latency_ms"]["median"].get<double>(),
              out["latency_ms"]["p99"].get<double>(), load.events.load(), out["rss_mb"]["first"].get<double>(),
              out["rss_mb"]["last"].get<double>(), out["fds"]["first"].get<double>(), out["fds"]["last"].get<double>(),
              std::min<std::size_t>(20, runs.rss_mb.size()));
  if (!a.json.empty()) brdf::write_json(a.json, out);
  return runs.complete == a.scans && load.poll_errors == 0 ? 0 : 1;
}

}  // namespace

Action add_soak(CLI::App& app) {
  auto a = std::make_shared<SoakArgs>();
  app.add_option("--config", a->config, "Gantry description (simulated)")->required();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--scans", a->scans, "Back-to-back scans")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--samples", a->samples, "Samples per scan")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--clients", a->clients, "Clients polling the status")->capture_default_str()->check(CLI::Range(0, 64));
  app.add_option("--data", a->data, "Data folder (default: a fresh temporary one, removed afterwards)");
  app.add_flag("--keep-files", a->keep, "Keep every scan's folder (about 35 MB each); by default a completed scan's folder is removed");
  app.add_option("--json", a->json, "Write the figures as JSON");
  return [a]() -> int { return run_soak(*a); };
}

}  // namespace gantry::daemon::cli
