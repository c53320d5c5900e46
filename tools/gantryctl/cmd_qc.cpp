#include <cstdio>

#include "base/input_file.h"
#include "commands.h"
#include "follow.h"

namespace gantryctl {
namespace {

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
  if (qc.contains("stopped_because")) std::printf("  %s\n", text(qc, "stopped_because").c_str());
  if (qc.contains("advice")) std::printf("  what would decide it: %s\n", text(qc, "advice").c_str());
  if (qc.contains("plot")) std::printf("  plot: %s (gantryctl fetch %s --out DIR)\n", text(qc, "plot").c_str(), id.c_str());
  if (qc.contains("reports")) std::printf("  report for the customer: qc-report.html, qc-report.csv (gantryctl fetch %s --out DIR)\n", id.c_str());
}

struct Args {
  std::string reference, material, tolerances, name = "qc";
  int samples = 20, min_samples = 3, confirm = 2;
  bool no_early_stop = false;
};

// Queues the job, waits for it, and gives its verdict as the exit code (interfaces.md).
int run_qc(Globals& g, const Args& a) {
  nlohmann::json q = {{"reference", a.reference}, {"early_stop", !a.no_early_stop}, {"min_samples", a.min_samples}, {"confirm", a.confirm}};
  if (!a.tolerances.empty()) q["tolerances"] = brdf::read_json_input(a.tolerances, "tolerances");
  nlohmann::json body = {{"name", a.name}, {"samples", a.samples}, {"qc", q}};
  if (!a.material.empty()) body["material"] = a.material;
  const nlohmann::json r = g.api().post(kApi + "/scans", body);
  const std::string id = r.value("scan", std::string());
  if (g.json) print(r);
  else std::printf("QC job %s queued (position %d)\n", id.c_str(), r.value("position", 0));
  std::fflush(stdout);
  // Ctrl-C is exit 1 here: a QC job's codes other than its verdicts are 1 and 2 (interfaces.md).
  const nlohmann::json rec = wait_for_scan(g.api(), id, r.value("event_seq", std::uint64_t{0}), g.json, kFailure);
  if (rec.value("state", std::string()) != "complete") {
    if (g.json) print(rec);
    else summary(rec);
    return kFailure;
  }
  const nlohmann::json report = nlohmann::json::parse(g.api().get_bytes(kApi + "/scans/" + id + "/files/report.json"));
  const nlohmann::json qc = report.value("qc", nlohmann::json::object());
  if (g.json) print({{"scan", id}, {"qc", qc}});
  else qc_summary(id, qc);
  const std::string v = qc.value("verdict", std::string());
  return v == "pass" ? kQcPass : v == "fail" ? kQcFail : kQcUndecided;
}

}  // namespace

cli::Subcommand qc_command(Globals& g) {
  return {"qc", "Run a QC job against a golden reference and wait for its verdict (exit 0 pass, 3 fail, 4 could not decide, 1 or 2 errors)",
          [&g](CLI::App& c) {
            auto a = std::make_shared<Args>();
            c.add_option("--reference", a->reference,
                         "A complete scan's id, or a material the service knows (a MERL .binary in its --materials folder, analytic:...)")
                ->required();
            c.add_option("--material", a->material, "Simulated gantry: the part's material (as for scan)");
            c.add_option("--tolerances", a->tolerances, "Tolerances JSON file (docs/qc.md; default CIEDE2000 2, gloss 5 GU)");
            c.add_option("--name", a->name, "The part's name (history)")->capture_default_str();
            c.add_option("--samples", a->samples, "Most samples to measure")->capture_default_str()->check(CLI::Range(1, 200));
            c.add_option("--min-samples", a->min_samples, "No verdict from fewer samples")->capture_default_str()->check(CLI::Range(1, 200));
            c.add_option("--confirm", a->confirm, "Looks in a row with the same verdict before an early stop")
                ->capture_default_str()
                ->check(CLI::Range(1, 10));
            c.add_flag("--no-early-stop", a->no_early_stop, "Measure every planned sample even when the verdict is already decided");
            return [&g, a] {
              try {
                return run_qc(g, *a);
              } catch (const CallError& e) {
                // Every error of a QC job is 1 or 2, so that 3 and 4 always mean a verdict.
                throw CallError(e.exit_code() == kFailure ? kFailure : kRefused, e.what());
              }
            };
          }};
}

}  // namespace gantryctl
