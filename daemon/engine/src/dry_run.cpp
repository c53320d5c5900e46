#include "gantryd/engine/dry_run.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <vector>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "brdf/dirs_file.h"
#include "gantryd/engine/owner_lock.h"
#include "gantryd/engine/scan_job.h"
#include "gantryd/engine/truth_material.h"
#include "gantryd/formats/scan_folder.h"

namespace gantry::daemon {
namespace {

namespace fs = std::filesystem;

// The files a dry run may write into its folder: only these are ever removed as an earlier run's.
const std::vector<std::string> kRunFiles = {"run.json",     "request.json",          "config.json",  "plan.json",
                                           "journal.jsonl", "samples.json",          "report.json",  "reconstruction.binary",
                                           "truth.png",     "reconstruction.png",    "comparison.png", "inplane.png",
                                           "qc.png"};

bool private_name(const std::string& n) { return n.rfind(".run-", 0) == 0 || n == ".dry-run.lock"; }

// A dry run's folder holds one run, replaced as a whole: the run writes into a private folder inside
// it (OUT/.run-XXXXXX), and only once every file is written are they renamed into OUT, run.json last;
// then the files of the earlier run that this one did not write are removed. A run that fails to
// write (a full disk) or is killed leaves the earlier run as it was. A folder holding files no dry run
// wrote (no run.json: a fetched service scan) or an input of this run is refused.
class RunFolder {
 public:
  explicit RunFolder(const fs::path& out) : out_(out) {
    if (fs::exists(out) && !fs::is_directory(out)) throw brdf::InputError("out " + out.string() + ": exists and is not a folder");
    fs::create_directories(out);
    lock_ = std::make_unique<OwnerLock>(out / ".dry-run.lock", "folder " + out.string(),
                                        "gantryd dry-run, pid " + std::to_string(::getpid()));
    const fs::path marker = out / "run.json";
    std::vector<std::string> foreign;
    for (const auto& e : fs::directory_iterator(out)) {
      const std::string n = e.path().filename().string();
      if (private_name(n)) {
        if (n != ".dry-run.lock") fs::remove_all(e.path());  // a killed run's
      } else if (n != "run.json") {
        foreign.push_back(n);
      }
    }
    if (fs::exists(fs::symlink_status(marker)))
      earlier_ = earlier_run_files(brdf::read_json_for_display(marker, "run.json of an earlier run"), marker.string());
    else if (!foreign.empty())
      throw brdf::InputError("out " + out.string() + ": holds files no dry run wrote (" + foreign.front() +
                             (foreign.size() > 1 ? ", ..." : "") + "; no run.json); choose an empty folder or an earlier dry run's");
    brdf::check_output_folder(out, "dry-run folder");
    std::string tmpl = (out / ".run-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error(out.string() + ": cannot create a folder for the run: " + std::strerror(errno));
    staging_ = tmpl;
  }
  ~RunFolder() {
    std::error_code ec;
    if (!staging_.empty()) fs::remove_all(staging_, ec);
  }
  const fs::path& staging() const { return staging_; }

  // Moves the run's files into the folder, run.json (naming them) last, then removes the earlier run's others.
  void commit(const std::string& run) {
    brdf::check_output_folder(out_, "dry-run folder");  // inputs read during the run (a QC reference, DIRS.json)
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(staging_)) files.push_back(e.path().filename().string());
    std::sort(files.begin(), files.end());
    files.insert(files.begin(), "run.json");
    brdf::write_json(staging_ / "run.json", {{"run", run}, {"command", "gantryd dry-run"}, {"files", files}});
    for (const std::string& n : files) {
      if (n == "run.json") continue;
      const fs::path to = out_ / n;
      if (fs::is_directory(fs::symlink_status(to))) fs::remove_all(to);
      else brdf::check_output_target(to, "file of the run");
      fs::rename(staging_ / n, to);
    }
    fs::rename(staging_ / "run.json", out_ / "run.json");
    for (const std::string& n : earlier_)
      if (std::find(files.begin(), files.end(), n) == files.end() && std::find(kRunFiles.begin(), kRunFiles.end(), n) != kRunFiles.end() &&
          fs::is_regular_file(fs::symlink_status(out_ / n)))
        fs::remove(out_ / n);
  }

 private:
  fs::path out_, staging_;
  std::unique_ptr<OwnerLock> lock_;
  std::vector<std::string> earlier_;
};

std::string new_run_id() {
  const auto now = std::chrono::system_clock::now();
  char id[64];
  std::snprintf(id, sizeof id, "dry-run-%lld-%d",
                static_cast<long long>(std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count()),
                static_cast<int>(::getpid()));
  return id;
}

}  // namespace

std::filesystem::path default_model_path() {
  if (const char* e = std::getenv("GANTRY_MODEL"); e && *e) return e;
  return GANTRY_DEFAULT_MODEL;
}

DryRunResult dry_run(const DryRunOptions& o) {
  validate(o.request);
  BackendOptions bo;
  bo.skip_sim_waits = true;  // one thread waits: protocol peers' simulated time need not be slept
  // Opened (and noted as an input) before the folder's earlier run is cleared.
  const std::string part_spec = o.request.material.empty() ? std::string(kDefaultMaterial) : o.request.material;
  const auto truth = open_truth_material(part_spec);
  bo.sim_material = truth;
  if (o.sim_physics) bo.sim_physics = o.sim_physics();
  bo.wrap_axis = o.wrap_axis;
  if (o.plan_cache && brdf::path_within(*o.plan_cache, o.out))
    throw brdf::InputError("plan cache " + o.plan_cache->string() + ": inside the output folder " + o.out.string() +
                           ", which holds only the run's files; choose another folder");
  ScanSession session(o.config, o.model, std::move(bo), o.request.sim_seed,
                      o.plan_cache ? std::optional<PlanCache>(*o.plan_cache) : std::nullopt);
  if (!session.simulated())
    throw brdf::InputError(o.config.string() + ": dry-run needs a simulated gantry (every backend \"sim\")");
  // The part's material is the one opened above; any other (a QC reference) is opened by its own spec.
  session.set_material_resolver([truth, part_spec](const std::string& spec) {
    return spec == part_spec ? truth : open_truth_material(spec);
  });
  // Inputs named on the command line that the run reads later (planning, QC) are refused here already;
  // any other is refused before the run's files are moved in (RunFolder::commit).
  for (const auto& [flag, value] : {std::pair<const char*, std::string>{"--directions", o.request.directions},
                                    {"--qc-reference", o.request.qc ? o.request.qc->reference : std::string()}})
    if (!value.empty() && fs::exists(value) && brdf::path_within(value, o.out))
      throw brdf::InputError("out " + o.out.string() + ": holds " + flag + " " + value + ", an input of this run; choose another folder");
  RunFolder folder(o.out);
  const std::string run = new_run_id();
  spdlog::info("dry run {}: {} n = {} on {}", run, o.request.directions, o.request.samples, session.gantry().config.name);
  JobControl control;
  ScanJobOptions jo;
  jo.scan_id = run;
  jo.folder = folder.staging();
  // One line per stage, step and sample, not one per restart of the optimiser or step of the warm-up.
  jo.on_progress = [last = std::string()](const ScanProgress& p) mutable {
    std::string now = p.stage + "|" + p.step + "|" + std::to_string(p.done);
    if (now == last) return;
    last = std::move(now);
    spdlog::info("{}: {}{}{} {}/{}, {:.0f} s left", p.scan, p.stage, p.step.empty() ? "" : ": ", p.step, p.done, p.total, p.left_s);
  };
  const ScanReport r = run_scan_job(session, o.request, control, jo);
  folder.commit(run);
  DryRunResult res;
  res.report = r.json;
  res.complete = r.status == ScanState::complete;
  res.mapped_rmse = r.mapped_rmse.value_or(0);
  res.mapped_rmse_noise_free = r.mapped_rmse_noise_free.value_or(0);
  return res;
}

}  // namespace gantry::daemon
