// `gantryd qc-study`: the early-stop statistics of QC jobs on simulated parts (docs/qc.md). For each
// reference material a reference scan; for each part a QC job with early stop and the same part
// measured in full (every planned sample, a fresh simulation of the part), both against that
// reference. Reports how many samples pass and fail verdicts take, and how often the early verdict
// differs from the full scan's and from the truth's (the simulated part's own figures).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <filesystem>
#include <memory>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "brdf/dirs_file.h"
#include "commands.h"
#include "gantryd/engine/dry_run.h"
#include "gantryd/engine/qc_report.h"
#include "gantryd/engine/scan_job.h"
#include "gantryd/engine/truth_material.h"

namespace gantry::daemon::cli {

namespace {

namespace fs = std::filesystem;

// The variations of a production part, from the same material to clearly different ones.
const std::vector<std::string> kVariations = {"", "", ",tint=1.03/1/1", ",tint=1.1/1/1", ",tint=1/1/0.9", ",roughness=1.3",
                                              ",roughness=2"};

// Measured materials that are one product in several batches: files whose stems differ only in a
// trailing number (MERL's blue-metallic-paint and blue-metallic-paint2), two or more of them.
struct MaterialFamily {
  std::string name;  // the stem without its number
  std::vector<fs::path> files;  // sorted: the first is the reference
};

std::vector<MaterialFamily> material_families(const std::string& dir) {
  std::map<std::string, std::vector<fs::path>> by_name;
  for (const fs::path& p : material_files(dir)) {
    std::string stem = p.stem().string();
    while (!stem.empty() && std::isdigit(static_cast<unsigned char>(stem.back()))) stem.pop_back();
    by_name[stem].push_back(p);
  }
  std::vector<MaterialFamily> out;
  for (auto& [name, files] : by_name)
    if (files.size() >= 2) out.push_back({name, std::move(files)});
  if (out.empty())
    throw brdf::InputError("--materials " + dir + ": no two material files whose names differ only in a trailing number");
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct StudyArgs {
  std::string config, model, out, materials;
  std::vector<int> references{1001, 1002, 1006, 1007};
  int samples = 20;
  std::uint64_t seed = 11;
};

// The study's scans, each in its own folder under `out`, every one required to complete.
class Study {
 public:
  Study(const StudyArgs& a, ScanSession& session) : a_(a), out_(a.out), session_(session), sim_seed_(a.seed) {}

  ScanReport run(const std::string& id, ScanRequest r) {
    const fs::path folder = out_ / id;
    fs::remove_all(folder);
    fs::create_directories(folder);
    r.name = id;
    r.render = false;
    ScanJobOptions o;
    o.scan_id = id;
    o.folder = folder;
    const ScanReport rep = run_scan_job(session_, r, control_, o);
    if (rep.status != ScanState::complete) throw brdf::InputError("scan " + id + ": " + state_name(rep.status) + ": " + rep.error.value_or(""));
    return rep;
  }

  // The golden scan of reference material `spec`, in folder ref-`key`.
  void reference(const std::string& key, const std::string& spec) {
    ScanRequest rr;
    rr.samples = a_.samples;
    rr.material = spec;
    run("ref-" + key, rr);
  }

  // Part `spec` against the golden scan ref-`key` (material `ref_spec`): a QC job with early stop and
  // the same part measured in full, each a fresh simulation.
  void part(const std::string& key, const std::string& ref_spec, const std::string& spec, int k) {
    ScanRequest q;
    q.samples = a_.samples;
    q.material = spec;
    q.qc = QcRequest{};
    q.qc->reference = (out_ / ("ref-" + key)).string();
    const std::string id = "part-" + key + "-" + std::to_string(k);
    q.sim_seed = sim_seed_++;
    const ScanReport early = run(id + "-early", q);
    q.qc->early_stop = false;
    q.sim_seed = sim_seed_++;
    const ScanReport full = run(id + "-full", q);
    const nlohmann::json& eq = early.json["qc"];
    const nlohmann::json& fq = full.json["qc"];
    const std::string ev = eq["verdict"], fv = fq["verdict"], tv = fq["truth"].value("verdict", std::string("unknown"));
    const int n = eq["samples_used"];
    if (ev == "pass") pass_n_.push_back(n);
    if (ev == "fail") fail_n_.push_back(n);
    if (ev != "undecided") ++early_decided_;
    if (ev != "undecided" && fv != "undecided" && ev != fv) ++early_vs_full_;
    if (ev != "undecided" && ev != tv) ++early_vs_truth_;
    if (fv != "undecided" && fv != tv) ++full_vs_truth_;
    // The full job's intervals against the part's true differences (the stated coverage is 95 %).
    const QcCoverage cov = qc_interval_coverage(fq);
    (built_in_material(spec) ? analytic_coverage_ : measured_coverage_) += cov;
    const std::string shown = spec.size() > 34 ? "..." + spec.substr(spec.size() - 31) : spec;
    std::printf("%-34s %-10s %3d %-10s %-10s dE00 %d/%d gloss %d/%d in the interval\n", shown.c_str(), ev.c_str(), n, fv.c_str(),
                tv.c_str(), cov.colour_covered, cov.colour_total, cov.gloss_covered, cov.gloss_total);
    std::fflush(stdout);
    parts_.push_back({{"part", spec}, {"reference", ref_spec}, {"early", ev}, {"early_samples", n}, {"full", fv},
                      {"truth", tv}, {"early_scan", id + "-early"}, {"full_scan", id + "-full"}});
  }

  void write() const {
    const nlohmann::json summary = {{"parts", parts_.size()},
                                    {"early_decided", early_decided_},
                                    {"pass_verdicts", pass_n_.size()},
                                    {"pass_median_samples", median(pass_n_)},
                                    {"fail_verdicts", fail_n_.size()},
                                    {"fail_median_samples", median(fail_n_)},
                                    {"early_disagrees_with_full", early_vs_full_},
                                    {"early_disagrees_with_truth", early_vs_truth_},
                                    {"full_disagrees_with_truth", full_vs_truth_},
                                    {"samples_planned", a_.samples},
                                    {"interval_coverage", coverage_json()}};
    brdf::write_json(out_ / "study.json", {{"summary", summary}, {"parts", parts_}});
    std::printf("%zu parts: %d decided within the plan; pass after median %.1f samples (%zu), fail after median %.1f (%zu) of %d; "
                "early vs full disagree %d, early vs truth %d, full vs truth %d -> %s\n",
                parts_.size(), early_decided_, median(pass_n_), pass_n_.size(), median(fail_n_), fail_n_.size(), a_.samples,
                early_vs_full_, early_vs_truth_, full_vs_truth_, (out_ / "study.json").c_str());
    QcCoverage all = analytic_coverage_;
    all += measured_coverage_;
    print_coverage("all parts", all);
    if (measured_coverage_.colour_total > 0) {
      print_coverage("analytic parts", analytic_coverage_);
      print_coverage("measured parts", measured_coverage_);
    }
  }

 private:
  static void print_coverage(const char* which, const QcCoverage& c) {
    const auto share = [](int k, int n) { return n ? 100.0 * k / n : 0.0; };
    std::printf("interval coverage of the full jobs, %s (stated 95 %%): dE00 %d of %d (%.1f %%; within twice the tolerance %d of %d, "
                "%.1f %%), gloss %d of %d (%.1f %%)\n",
                which, c.colour_covered, c.colour_total, share(c.colour_covered, c.colour_total), c.colour_near_covered,
                c.colour_near_total, share(c.colour_near_covered, c.colour_near_total), c.gloss_covered, c.gloss_total,
                share(c.gloss_covered, c.gloss_total));
  }

  static nlohmann::json coverage_json(const QcCoverage& c) {
    return {{"dE00", {{"covered", c.colour_covered}, {"total", c.colour_total}}},
            {"dE00_within_twice_tolerance", {{"covered", c.colour_near_covered}, {"total", c.colour_near_total}}},
            {"gloss", {{"covered", c.gloss_covered}, {"total", c.gloss_total}}}};
  }

  nlohmann::json coverage_json() const {
    QcCoverage all = analytic_coverage_;
    all += measured_coverage_;
    nlohmann::json j = coverage_json(all);
    j["stated"] = 0.95;
    j["analytic"] = coverage_json(analytic_coverage_);
    j["measured"] = coverage_json(measured_coverage_);
    return j;
  }

 private:
  const StudyArgs& a_;
  const fs::path out_;
  ScanSession& session_;
  JobControl control_;
  std::uint64_t sim_seed_;
  nlohmann::json parts_ = nlohmann::json::array();
  std::vector<double> pass_n_, fail_n_;
  int early_vs_full_ = 0, early_vs_truth_ = 0, full_vs_truth_ = 0, early_decided_ = 0;
  QcCoverage analytic_coverage_, measured_coverage_;
};

int run_study(const StudyArgs& a) {
  const fs::path out = a.out;
  if (fs::exists(out) && !fs::is_directory(out)) throw brdf::InputError("--out " + a.out + ": exists and is not a folder");
  // Refused before anything is written.
  const auto families = a.materials.empty() ? std::vector<MaterialFamily>{} : material_families(a.materials);
  fs::create_directories(out);
  const fs::path model = a.model.empty() ? default_model_path() : fs::path(a.model);
  ScanSession session(a.config, model);
  if (!session.simulated()) throw brdf::InputError("--config " + a.config + ": qc-study needs the simulated gantry");
  Study study(a, session);
  std::printf("%-34s %-10s %3s %-10s %-10s\n", "part", "early", "n", "full", "truth");
  for (int ref : a.references) {
    const std::string key = std::to_string(ref), spec = "analytic:" + key;
    study.reference(key, spec);
    int k = 0;
    for (const std::string& v : kVariations) study.part(key, spec, spec + v, k++);
  }
  // Measured materials: the family's first file the reference, itself twice and its siblings the parts.
  for (const MaterialFamily& f : families) {
    const std::string ref = f.files.front().string();
    study.reference(f.name, ref);
    int k = 0;
    for (int again = 0; again < 2; ++again) study.part(f.name, ref, ref, k++);
    for (std::size_t i = 1; i < f.files.size(); ++i) study.part(f.name, ref, f.files[i].string(), k++);
  }
  study.write();
  return 0;
}

}  // namespace

Action add_qc_study(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  app.add_option("--config", a->config, "Gantry description (JSON); every backend must be \"sim\"")->required();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--out", a->out, "Folder for the scans and study.json")->required();
  app.add_option("--references", a->references, "Indices of the analytic reference materials")->capture_default_str();
  app.add_option("--materials", a->materials,
                 "Folder of measured materials (.binary, .json): each family of files whose names differ only in a trailing "
                 "number adds its first as a reference, itself and the others as parts");
  app.add_option("--samples", a->samples, "Samples a full scan measures")->capture_default_str()->check(CLI::Range(2, 200));
  app.add_option("--seed", a->seed, "First simulation seed of the parts")->capture_default_str();
  return [a] { return run_study(*a); };
}

}  // namespace gantry::daemon::cli
