// gantryctl: the technician's command line over gantryd's HTTP API (docs/cli.md). Exit codes in
// api_client.h.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>

#include <CLI/CLI.hpp>

#include "api_client.h"
#include "cli/run_tool.h"
#include "brdf/error.h"
#include "brdf/input_file.h"
#include "brdf/output_file.h"
#include "gantryd/token_file.h"
#include "follow.h"

namespace {

namespace fs = std::filesystem;
using gantryctl::ApiClient;
using gantryctl::CallError;

void print(const nlohmann::json& j) {
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

std::string text(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string("-");
}

std::string num(const nlohmann::json& j, const char* key, const char* fmt = "%.4f") {
  if (!j.contains(key) || !j[key].is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, j[key].get<double>());
  return b;
}

void summary(const nlohmann::json& rec) {
  std::printf("scan %s (%s): %s, %d of %d samples, mapped RMSE %s (noise-free %s), scan time %s s%s%s\n", text(rec, "scan").c_str(),
              text(rec, "name").c_str(), text(rec, "state").c_str(), rec.value("samples_done", 0), rec.value("n", 0),
              num(rec, "mapped_rmse").c_str(), num(rec, "mapped_rmse_noise_free").c_str(), num(rec, "scan_time_s", "%.1f").c_str(),
              rec.contains("error") && rec["error"].is_string() ? "; " : "", rec.contains("error") && rec["error"].is_string() ? rec["error"].get<std::string>().c_str() : "");
}

int finish(ApiClient& api, const std::string& id, std::uint64_t seq, bool json) {
  const nlohmann::json rec = gantryctl::wait_for_scan(api, id, seq, json);
  if (json) print(rec);
  else summary(rec);
  return gantryctl::exit_for_status(rec.value("state", std::string()));
}

// The QC figures in a technician's words: the verdict, then each criterion with its interval.
void qc_summary(const std::string& id, const nlohmann::json& qc) {
  std::printf("QC %s: %s after %d of %d samples%s (reference %s %s)\n", id.c_str(), text(qc, "verdict").c_str(),
              qc.value("samples_used", 0), qc.value("samples_planned", 0), qc.value("stopped_early", false) ? ", stopped early" : "",
              text(qc["reference"], "kind").c_str(), text(qc["reference"], "spec").c_str());
  std::printf("  %-10s %9s %19s %9s %9s  %s\n", "criterion", "value", "interval", "tolerance", "margin", "state");
  for (const auto& c : qc.value("criteria", nlohmann::json::array())) {
    char interval[48];
    std::snprintf(interval, sizeof interval, "[%.3f, %.3f]", c.value("low", 0.0), c.value("high", 0.0));
    std::printf("  %-10s %9.3f %19s %9s %9s  %s\n", text(c, "name").c_str(), c.value("value", 0.0), interval,
                num(c, "tolerance", "%.3f").c_str(), num(c, "margin", "%.3f").c_str(), text(c, "state").c_str());
  }
  if (qc.contains("plot")) std::printf("  plot: %s (gantryctl fetch %s --out DIR)\n", text(qc, "plot").c_str(), id.c_str());
}

// A file name as the service lists it: NAME or frames/NAME, nothing that leaves the output folder.
bool safe_file_name(const std::string& n) {
  static const std::regex re(R"((frames/)?[A-Za-z0-9_][A-Za-z0-9._-]{0,127})");
  return n.size() <= 135 && std::regex_match(n, re);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gantryctl - drive gantryd over its HTTP API (docs/cli.md)"};
  app.require_subcommand(1);
  app.fallthrough();
  std::string url, token_file;
  bool json = false;
  app.add_option("--url", url, "The service (default $GANTRY_URL, else http://127.0.0.1:8750)");
  app.add_option("--token-file", token_file, "Bearer token file (default $GANTRY_TOKEN_FILE)");
  app.add_flag("--json", json, "Machine-readable output: JSON objects, one per line");

  struct ScanArgs {
    int samples = 20;
    std::string name, material, operator_name, directions = "optimized";
    std::uint64_t seed = 1;
    bool wait = false, raw_frames = false;
  } sa;
  auto* scan = app.add_subcommand("scan", "Queue a scan (with --wait: follow it with a progress bar until it ends)");
  scan->add_option("--samples", sa.samples, "Number of samples")->capture_default_str()->check(CLI::Range(1, 200));
  scan->add_option("--name", sa.name, "The sample's name")->required();
  scan->add_option("--material", sa.material, "Simulated gantry: the material (analytic:INDEX, sample:NAME or a name the service knows)");
  scan->add_option("--operator", sa.operator_name, "Who runs the scan (history)");
  scan->add_option("--directions", sa.directions, "optimized | table1 | industry | random")->capture_default_str();
  scan->add_option("--seed", sa.seed, "Direction optimiser seed")->capture_default_str();
  scan->add_flag("--raw-frames", sa.raw_frames, "Keep the raw frames in the scan's folder");
  scan->add_flag("--wait", sa.wait, "Wait until the scan ends; the exit code says how it ended");
  struct QcArgs {
    std::string reference, material, tolerances, name = "qc";
    int samples = 20, min_samples = 3, confirm = 2;
    bool no_early_stop = false;
  } qa;
  auto* qcmd = app.add_subcommand("qc", "Run a QC job against a golden reference and wait for its verdict "
                                        "(exit 0 pass, 3 fail, 4 could not decide, 1 or 2 errors)");
  qcmd->add_option("--reference", qa.reference,
                   "A complete scan's id, or a material the service knows (a MERL .binary in its --materials folder, analytic:...)")
      ->required();
  qcmd->add_option("--material", qa.material, "Simulated gantry: the part's material (as for scan)");
  qcmd->add_option("--tolerances", qa.tolerances, "Tolerances JSON file (docs/qc.md; default CIEDE2000 2, gloss 5 GU)");
  qcmd->add_option("--name", qa.name, "The part's name (history)")->capture_default_str();
  qcmd->add_option("--samples", qa.samples, "Most samples to measure")->capture_default_str()->check(CLI::Range(1, 200));
  qcmd->add_option("--min-samples", qa.min_samples, "No verdict from fewer samples")->capture_default_str()->check(CLI::Range(1, 200));
  qcmd->add_option("--confirm", qa.confirm, "Looks in a row with the same verdict before an early stop")
      ->capture_default_str()->check(CLI::Range(1, 10));
  qcmd->add_flag("--no-early-stop", qa.no_early_stop, "Measure every planned sample even when the verdict is already decided");
  auto* status = app.add_subcommand("status", "The service's state, the running scan and the gantry");
  auto* pause = app.add_subcommand("pause", "Pause the running scan after its current sample");
  std::string resume_id;
  bool resume_wait = false;
  auto* resume = app.add_subcommand("resume", "Resume the paused scan, or (with SCAN) continue an interrupted one");
  resume->add_option("SCAN", resume_id, "An interrupted, aborted, stopped or failed scan");
  resume->add_flag("--wait", resume_wait, "Wait until the scan ends");
  auto* abort = app.add_subcommand("abort", "Abort the running scan (its journal is kept; it can resume)");
  auto* estop = app.add_subcommand("estop", "Emergency stop: every axis now; latched until `gantryctl reset`");
  auto* reset = app.add_subcommand("reset", "Clear a latched emergency stop");
  auto* home = app.add_subcommand("home", "Home the axes");
  std::string cancel_id;
  auto* cancel = app.add_subcommand("cancel", "Remove a queued scan from the queue");
  cancel->add_option("SCAN", cancel_id, "The queued scan")->required();
  struct HistoryArgs {
    std::string name, status, since, until, qc_verdict;
    int limit = 20;
  } ha;
  auto* history = app.add_subcommand("history", "Past scans, newest first");
  history->add_option("--name", ha.name, "Only this sample name");
  history->add_option("--status", ha.status, "Only this status (complete, failed, aborted, stopped, interrupted, ...)");
  history->add_option("--since", ha.since, "Queued on or after (YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ)");
  history->add_option("--until", ha.until, "Queued before");
  history->add_option("--qc-verdict", ha.qc_verdict, "Only QC jobs with this verdict (pass, fail, undecided)");
  history->add_option("--limit", ha.limit, "At most this many")->capture_default_str()->check(CLI::Range(1, 10000));
  std::string fetch_id, fetch_out;
  auto* fetch = app.add_subcommand("fetch", "Download a scan's files (report.json, reconstruction.binary, PNGs, journal)");
  fetch->add_option("SCAN", fetch_id, "The scan")->required();
  fetch->add_option("--out", fetch_out, "Output folder")->required();

  if (const auto code = cli::parse_command_line(app, argc, argv)) return *code;  // bad usage: 2 = kRefused
  const std::string who = "gantryctl " + app.get_subcommands().front()->get_name();
  try {
    gantryctl::Endpoint ep;
    if (!url.empty()) ep.url = url;
    else if (const char* u = std::getenv("GANTRY_URL"); u && *u) ep.url = u;
    if (token_file.empty())
      if (const char* t = std::getenv("GANTRY_TOKEN_FILE"); t && *t) token_file = t;
    if (!token_file.empty()) {
      ep.token = gantry::daemon::read_token_file(token_file);  // refused when others can read it, as the service does
    }
    ApiClient api(ep);
    const std::string v1 = "/api/v1";

    if (scan->parsed()) {
      nlohmann::json body = {{"name", sa.name}, {"samples", sa.samples}, {"directions", sa.directions}, {"seed", sa.seed},
                             {"raw_frames", sa.raw_frames}};
      if (!sa.material.empty()) body["material"] = sa.material;
      if (!sa.operator_name.empty()) body["operator"] = sa.operator_name;
      const nlohmann::json r = api.post(v1 + "/scans", body);
      const std::string id = r.value("scan", std::string());
      if (json) print(r);
      else std::printf("scan %s queued (position %d)\n", id.c_str(), r.value("position", 0));
      std::fflush(stdout);
      if (!sa.wait) return 0;
      return finish(api, id, r.value("event_seq", std::uint64_t{0}), json);
    }
    if (qcmd->parsed()) {
      nlohmann::json q = {{"reference", qa.reference}, {"early_stop", !qa.no_early_stop}, {"min_samples", qa.min_samples}, {"confirm", qa.confirm}};
      if (!qa.tolerances.empty()) q["tolerances"] = brdf::read_json_input(qa.tolerances, "tolerances");
      nlohmann::json body = {{"name", qa.name}, {"samples", qa.samples}, {"qc", q}};
      if (!qa.material.empty()) body["material"] = qa.material;
      try {
        const nlohmann::json r = api.post(v1 + "/scans", body);
        const std::string id = r.value("scan", std::string());
        if (json) print(r);
        else std::printf("QC job %s queued (position %d)\n", id.c_str(), r.value("position", 0));
        std::fflush(stdout);
        const nlohmann::json rec = gantryctl::wait_for_scan(api, id, r.value("event_seq", std::uint64_t{0}), json);
        if (rec.value("state", std::string()) != "complete") {
          if (json) print(rec);
          else summary(rec);
          return gantryctl::kFailure;
        }
        const nlohmann::json report = nlohmann::json::parse(api.get_bytes(v1 + "/scans/" + id + "/files/report.json"));
        const nlohmann::json qc = report.value("qc", nlohmann::json::object());
        if (json) print({{"scan", id}, {"qc", qc}});
        else qc_summary(id, qc);
        const std::string v = qc.value("verdict", std::string());
        return v == "pass" ? gantryctl::kQcPass : v == "fail" ? gantryctl::kQcFail : gantryctl::kQcUndecided;
      } catch (const CallError& e) {
        std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
        return e.exit_code() == gantryctl::kFailure ? gantryctl::kFailure : gantryctl::kRefused;
      }
    }
    if (status->parsed()) {
      const nlohmann::json s = api.get(v1 + "/status");
      if (json) {
        print(s);
        return 0;
      }
      std::printf("state: %s\n", text(s, "state").c_str());
      if (s["scan"].is_string())
        std::printf("scan: %s (%s), %s, sample %d of %d\n", text(s, "scan").c_str(), text(s, "name").c_str(), text(s, "stage").c_str(),
                    s.value("samples_done", 0), s.value("samples_total", 0));
      std::printf("queue: %zu scan(s)\n", s.value("queue", nlohmann::json::array()).size());
      const auto& g = s["gantry"];
      std::printf("gantry: %s%s\n", text(g, "name").c_str(), g.value("simulated", false) ? " (simulated)" : "");
      for (const auto& a : g.value("axes", nlohmann::json::array())) {
        if (a.contains("fault")) std::printf("  %-12s FAULT %s\n", text(a, "name").c_str(), text(a, "fault").c_str());
        else
          std::printf("  %-12s %10.3f %-3s %s%s%s\n", text(a, "name").c_str(), a.value("position", 0.0), text(a, "unit").c_str(),
                      a.value("homed", false) ? "homed" : "not homed", a.value("moving", false) ? ", moving" : "",
                      a.value("alarm", false) ? (", ALARM " + text(a, "alarm_text")).c_str() : "");
      }
      return 0;
    }
    auto simple = [&](const std::string& path) {
      const nlohmann::json r = api.post(v1 + path);
      if (json) print(r);
      else std::printf("%s\n", r.dump().c_str());
      return 0;
    };
    if (pause->parsed()) return simple("/pause");
    if (abort->parsed()) return simple("/abort");
    if (estop->parsed()) return simple("/estop");
    if (reset->parsed()) return simple("/reset");
    if (home->parsed()) return simple("/home");
    if (cancel->parsed()) return simple("/scans/" + gantryctl::url_encode(cancel_id) + "/cancel");
    if (resume->parsed()) {
      if (resume_id.empty()) return simple("/resume");
      const nlohmann::json r = api.post(v1 + "/scans/" + gantryctl::url_encode(resume_id) + "/resume");
      if (json) print(r);
      else std::printf("scan %s queued again (%d samples journaled)\n", resume_id.c_str(), r.value("resumed_samples", 0));
      if (!resume_wait) return 0;
      return finish(api, resume_id, r.value("event_seq", std::uint64_t{0}), json);
    }
    if (history->parsed()) {
      std::string q = "?limit=" + std::to_string(ha.limit);
      if (!ha.name.empty()) q += "&name=" + gantryctl::url_encode(ha.name);
      if (!ha.status.empty()) q += "&status=" + gantryctl::url_encode(ha.status);
      if (!ha.since.empty()) q += "&since=" + gantryctl::url_encode(ha.since);
      if (!ha.until.empty()) q += "&until=" + gantryctl::url_encode(ha.until);
      if (!ha.qc_verdict.empty()) q += "&qc_verdict=" + gantryctl::url_encode(ha.qc_verdict);
      const nlohmann::json h = api.get(v1 + "/history" + q);
      if (json) {
        print(h);
        return 0;
      }
      std::printf("%-20s %-20s %-12s %4s %-20s %10s %-9s\n", "scan", "name", "status", "n", "queued", "mapped RMSE", "QC");
      for (const auto& r : h.value("scans", nlohmann::json::array()))
        std::printf("%-20s %-20s %-12s %4d %-20s %10s %-9s\n", text(r, "scan").c_str(), text(r, "name").substr(0, 20).c_str(),
                    text(r, "status").c_str(), r.value("n", 0), text(r, "queued_at").c_str(), num(r, "mapped_rmse").c_str(),
                    text(r, "qc_verdict").c_str());
      return 0;
    }
    if (fetch->parsed()) {
      const std::string base = v1 + "/scans/" + gantryctl::url_encode(fetch_id);
      const nlohmann::json list = api.get(base + "/files");
      if (fs::exists(fetch_out) && !fs::is_directory(fetch_out)) throw brdf::InputError("--out " + fetch_out + ": exists and is not a folder");
      // One scan per folder: a folder that holds anything must hold this scan (its .gantry-scan names it).
      const fs::path marker = fs::path(fetch_out) / ".gantry-scan";
      if (fs::is_directory(fetch_out) && !fs::is_empty(fetch_out)) {
        const std::string held = fs::is_regular_file(fs::symlink_status(marker)) ? brdf::read_file_unnoted(marker, 256, "scan marker") : "";
        if (held != fetch_id + "\n")
          throw brdf::InputError("--out " + fetch_out + ": holds " + (held.empty() ? std::string("other files") : "scan " + held.substr(0, held.size() - 1)) +
                                 "; fetch into an empty folder (or one holding scan " + fetch_id + ")");
      }
      // The files as one set: all fetched under temporary names, then renamed into place.
      brdf::OutputSet set;
      std::size_t n = 0, bytes = 0;
      for (const auto& f : list.value("files", nlohmann::json::array())) {
        if (!f.is_string() || !safe_file_name(f.get<std::string>()))
          throw CallError(gantryctl::kFailure, "the service listed a file name that is not safe: " + f.dump().substr(0, 80));
        const std::string name = f.get<std::string>();
        const fs::path target = fs::path(fetch_out) / name;
        fs::create_directories(target.parent_path());
        const std::string data = api.get_bytes(base + "/files/" + name);
        brdf::write_output_file(set.add(target, "fetched file"), data, "fetched file");
        ++n;
        bytes += data.size();
      }
      brdf::write_output_file(set.add(marker, "scan marker"), fetch_id + "\n", "scan marker");
      set.commit();
      if (json) print({{"scan", fetch_id}, {"files", n}, {"bytes", bytes}, {"out", fetch_out}});
      else std::printf("%zu files (%zu bytes) of scan %s -> %s\n", n, bytes, fetch_id.c_str(), fetch_out.c_str());
      return 0;
    }
  } catch (const CallError& e) {
    std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
    return e.exit_code();
  } catch (const brdf::InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return gantryctl::kRefused;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: failure: %s\n", who.c_str(), e.what());
    return gantryctl::kFailure;
  }
  return gantryctl::kRefused;
}
