#include "gantryd/engine/scan_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "base/utc_time.h"
#include "brdf/dirs_file.h"
#include "brdf/evaluation.h"
#include "brdf/image_difference.h"
#include "brdf/merl_binary.h"
#include "brdf/render.h"
#include "gantryd/engine/device_check.h"
#include "gantryd/engine/plot.h"
#include "gantryd/engine/qc_report.h"
#include "gantryd/engine/truth_material.h"
#include "gantryd/formats/journal.h"
#include "gantryd/formats/scan_folder.h"
#include "scan_files.h"
#include "sim/world.h"

namespace gantry::daemon {
namespace {

std::vector<brdf::Sample> brdf_samples(const std::vector<ScanSample>& from) {
  std::vector<brdf::Sample> v;
  for (const auto& s : from) v.push_back({s.measured, s.value.f, s.value.sigma});
  return v;
}

// One scan, in the order of its data: plan -> prepare (resume or start the folder) -> measure (each
// sample journaled) -> report what was measured -> reconstruct -> results (truth errors, renderings,
// QC). run_scan_job calls the phases; each leaves what the next reads in the members below.
class ScanJob {
 public:
  ScanJob(ScanSession& session, const ScanRequest& request, JobControl& control, const ScanJobOptions& o)
      : session_(session), request_(request), control_(control), o_(o), cfg_(session.gantry().config), model_(session.model()),
        dev_(session.devices()), journal_path_(o.folder / "journal.jsonl"), timer_("scan " + o.scan_id) {
    progress_.scan = o.scan_id;
    out_.scan = o.scan_id;
    ro_.pipeline = request.reconstruction;
    ro_.covariance = false;  // nothing of a scan uses mapped_sigma()
  }

  // The truth (simulation), the QC evaluator and the plan; a stop while planning ends the scan.
  std::optional<ScanReport> plan() {
    session_.check_material_allowed(request_);
    if (session_.simulated()) {
      truth_ = session_.resolve_material(request_.material);
      dev_.sim_world->set_material(truth_);
      dev_.sim_world->begin_scan();  // its noise as a fresh or a resumed scan would have it (world.h)
    }
    if (request_.qc)
      qc_ = std::make_unique<QcEvaluator>(session_.qc_predictor(), *request_.qc, session_.resolve_reference(request_.qc->reference),
                                          request_.reconstruction, truth_.get());
    out_.material_name = truth_ ? truth_->name() : request_.name;
    progress_.total = request_.samples;
    preparation_s_ = session_.scanner().preparation_estimate().total_s();
    progress_.left_s = preparation_s_;
    emit("planning");
    timer_.set_on_begin([&](const std::string& stage) { planning_step(stage); });
    try {
      sp_ = &session_.plan(request_, [&] { return control_.stop_requested(); }, &timer_, &plan_source_,
                           [&](int ended, int restarts) { optimiser_progress(ended, restarts); });
    } catch (const brdf::Cancelled&) {
      timer_.set_on_begin({});
      return end_stopped({{"name", request_.name}, {"request", to_json(request_)}}, "planning");
    }
    timer_.set_on_begin({});
    progress_.step.clear();
    progress_.step_left_s.reset();
    out_.samples_total = static_cast<int>(sp_->plan.poses.size());
    progress_.total = out_.samples_total;
    return std::nullopt;
  }

  // The folder: a fresh scan writes its request, config and plan; a resumed one checks them and
  // reads back its journal.
  void prepare() {
    remove_leftovers(o_.folder);
    if (o_.resume) {
      resume();
    } else {
      if (std::filesystem::exists(std::filesystem::symlink_status(journal_path_)))
        throw brdf::InputError(journal_path_.string() + ": a journal is already there (resume that scan, or use another folder)");
      brdf::write_json(o_.folder / "request.json", to_json(request_));
      brdf::write_json(o_.folder / "config.json", cfg_.raw);
      brdf::write_json(o_.folder / "plan.json", sp_->json);
    }
    out_.resumed_samples = static_cast<int>(resumed_.size());
    progress_.done = static_cast<int>(done_.size());
    measured_ = resumed_;
  }

  // Every pose not yet measured, each sample journaled before the next move.
  ScanResult measure() {
    JournalWriter journal(journal_path_);
    journal_ = &journal;
    if (request_.raw_frames) std::filesystem::create_directories(o_.folder / "frames");
    // The frame sink and the journal refer to this job: both let go when measuring ends, also when
    // the scan throws.
    struct Unhook {
      Measurer& measurer;
      JournalWriter*& journal;
      ~Unhook() {
        measurer.set_frame_sink({});
        journal = nullptr;
      }
    } unhook{session_.scanner().measurer(), journal_};
    unhook.measurer.set_frame_sink([&](const hw::Frame& f) { keep_frame(f); });
    t_start_ = dev_.clock->now_s();
    const auto t = timed(&timer_, "measure");
    const ScanResult scan = session_.scanner().run(sp_->plan, hooks());
    out_.scan_time_s = scan.total_s;
    out_.samples_done = static_cast<int>(measured_.size());
    return scan;
  }

  // report.json's account of the scan (identity, plan, samples, times, faults) and samples.json.
  void report(const ScanResult& scan) {
    nlohmann::json& rep = out_.json;
    rep["scan"] = o_.scan_id;
    rep["name"] = request_.name;
    rep["operator"] = request_.operator_name;
    rep["request"] = to_json(request_);
    rep["config"] = {{"file", cfg_.file}, {"name", cfg_.name}, {"hash", cfg_.hash}};
    rep["model"] = {{"file", session_.model_file().string()}, {"checksum", model_.checksum_hex()}, {"components", model_.components()}};
    if (truth_)
      rep["material"] = {{"spec", request_.material.empty() ? std::string(kDefaultMaterial) : request_.material}, {"name", truth_->name()}};
    rep["seeds"] = {{"directions", request_.seed}};
    if (dev_.sim_world) rep["seeds"]["simulation"] = dev_.sim_world->settings().seed;
    rep["directions"] = {{"set", request_.directions}, {"n", request_.samples}, {"condition_number", sp_->condition_number}};
    if (sp_->reachable_cells) rep["directions"]["reachable_cells"] = *sp_->reachable_cells;
    const Plan& plan = sp_->plan;
    rep["plan"] = {{"planned_time_s", plan.planned_time_s}, {"table_order_time_s", plan.table_order_time_s},
                   {"unreachable", plan.unreachable.size()}};
    final_samples_ = final_samples();
    rep["samples"] = samples_json();
    rep["resumed_samples"] = out_.resumed_samples;
    if (scan.calibration)
      rep["calibration"] = {{"k", scan.calibration->k}, {"k_sigma", scan.calibration->k_sigma},
                            {"light_zenith_deg", scan.calibration->light_zenith_deg},
                            {"camera_zenith_deg", scan.calibration->camera_zenith_deg}};
    rep["times"] = {{"homing_s", scan.homing_s}, {"warmup_s", scan.warmup_s}, {"dark_frames_s", scan.dark_s},
                    {"calibration_s", scan.calibration_s}, {"move_s", scan.move_s}, {"exposure_s", scan.exposure_s},
                    {"total_s", scan.total_s}};
    rep["skipped"] = {{"homing_runs", scan.homing_runs}, {"calibrations", scan.calibrations_done},
                      {"axes_moved", scan.motion.axes_moved}, {"plan_from_cache", plan_source_ != ScanSession::PlanSource::computed},
                      {"plan_source", plan_source_name(plan_source_)}};
    rep["faults"] = faults_json(scan);
    brdf::write_json(o_.folder / "samples.json", samples_file(final_samples_));
  }

  // A scan that ended on a fault or a stop before every pose: its report, as it stands.
  std::optional<ScanReport> end_if_incomplete(const ScanResult& scan) {
    if (!scan.error && (scan.ended_early || measured_.size() >= sp_->plan.poses.size())) return std::nullopt;
    out_.status = scan.stopped ? stopped_status(control_.stop_kind()) : ScanState::failed;
    out_.error = scan.error.value_or("not every pose measured");
    out_.json["status"] = state_name(out_.status);
    out_.json["error"] = *out_.error;
    if (qc_) out_.json["qc"] = qc_->report(out_.samples_total);
    out_.json["compute_s"] = timer_.json();
    brdf::write_json(o_.folder / "report.json", out_.json);
    emit(state_name(out_.status));
    return out_;
  }

  // The full BRDF from the final samples, outliers left out and reported.
  std::optional<ScanReport> reconstruct() {
    if (control_.stop_requested()) return end_stopped(out_.json, "reconstructing");
    emit("reconstructing");
    {
      const auto t = timed(&timer_, "reconstruct");
      rec_.emplace(brdf::reconstruct(model_, brdf_samples(final_samples_), ro_));
    }
    nlohmann::json& rep = out_.json;
    nlohmann::json again = nlohmann::json::array(), left_out = nlohmann::json::array();
    for (const auto& m : remeasured_) again.push_back(m.index);
    for (const auto& x : rec_->rejected()) {
      const int index = final_samples_[static_cast<std::size_t>(x.index)].index;
      left_out.push_back({{"index", index}, {"score", x.score}});
      rep["samples"][static_cast<std::size_t>(x.index)]["rejected"] = true;
      spdlog::warn("scan {}: sample {} left out of the reconstruction (robust z {:.1f} > {})", o_.scan_id, index, x.score,
                   ro_.outliers.threshold);
    }
    for (std::size_t i = 0; i < rec_->outlier_scores().size(); ++i) rep["samples"][i]["outlier_score"] = rec_->outlier_scores()[i];
    rep["outliers"] = {{"threshold", ro_.outliers.threshold}, {"remeasured", again}, {"rejected", left_out}};
    return std::nullopt;
  }

  // The MERL file, the errors against the truth, the renderings and the QC verdict; then complete.
  ScanReport results() {
    if (control_.stop_requested()) return end_stopped(out_.json, "reconstructing");
    emit("writing");
    {
      const auto t = timed(&timer_, "write.reconstruction_binary");
      brdf::write_merl_binary(o_.folder / "reconstruction.binary", rec_->to_merl_table());
    }
    out_.json["reconstruction"] = {{"file", "reconstruction.binary"}, {"components", rec_->settings().components},
                                   {"eta", rec_->settings().eta}, {"kernel_width", rec_->settings().kernel_width}};
    const brdf::RenderOptions ropt{request_.render_size_px, 2.0};
    const brdf::ReconstructedMaterial rm("reconstruction", *rec_);
    std::optional<brdf::Image> rec_image, truth_image;
    if (truth_) truth_errors(rm, ropt, &rec_image, &truth_image);
    if (control_.stop_requested()) return end_stopped(out_.json, "writing");
    if (request_.render) renderings(rm, ropt, rec_image, truth_image);
    if (control_.stop_requested()) return end_stopped(out_.json, "writing");
    if (qc_) {
      const auto t = timed(&timer_, "qc");
      qc_verdict();
    }
    out_.status = ScanState::complete;
    out_.json["status"] = state_name(ScanState::complete);
    out_.json["compute_s"] = timer_.json();
    brdf::write_json(o_.folder / "report.json", out_.json);
    progress_.done = out_.samples_done;
    progress_.left_s = 0;
    progress_.pose = nullptr;
    emit(state_name(ScanState::complete));
    return out_;
  }

 private:
  void emit(const std::string& stage) {
    progress_.stage = stage;
    if (stage != "planning" && stage != "preparing") {  // only they have steps
      progress_.step.clear();
      progress_.step_left_s.reset();
    }
    if (o_.on_progress) o_.on_progress(progress_);
  }

  // A stop where nothing moves (planning, reconstructing, writing): the scan ends as the stop asks,
  // with a report saying so; what was journaled stays for a resume.
  ScanReport end_stopped(nlohmann::json rep, const std::string& stage) {
    out_.status = stopped_status(control_.stop_kind());
    out_.error = std::string(stop_kind_name(control_.stop_kind())) + " while " + stage;
    rep["scan"] = o_.scan_id;
    rep["status"] = state_name(out_.status);
    rep["error"] = *out_.error;
    if (std::filesystem::is_directory(o_.folder)) brdf::write_json(o_.folder / "report.json", rep);
    out_.json = std::move(rep);
    emit(state_name(out_.status));
    return out_;
  }

  // The plan is deterministic (model, gantry, set, n, seed, restarts): a saved one must be the same,
  // a missing one is written again. Every journaled sample is taken as strictly as a fresh one.
  void resume() {
    const std::filesystem::path saved = o_.folder / "plan.json";
    if (std::filesystem::exists(std::filesystem::symlink_status(saved))) {
      require_same_poses(brdf::read_json_input(saved, "plan of the scan"), sp_->json["poses"], saved.string());
    } else {
      spdlog::warn("scan {}: {} is missing; planned again from the request (the same plan)", o_.scan_id, saved.string());
      brdf::write_json(saved, sp_->json);
    }
    if (std::filesystem::exists(journal_path_)) {
      JournalContents j = read_journal(journal_path_, cfg_, static_cast<int>(sp_->directions.size()));
      if (j.torn) {
        spdlog::warn("{}", *j.torn);
        std::filesystem::resize_file(journal_path_, j.valid_bytes);
      }
      resumed_ = std::move(j.samples);
    }
    for (const auto& s : resumed_) {
      check_resumed(s);
      done_.insert(s.index);
    }
    // Second measurements (attempt 2) are kept apart: they replace their first one only at the end.
    for (const auto& s : resumed_)
      if (s.attempt == 2) remeasured_.push_back(s);
    std::erase_if(resumed_, [](const ScanSample& s) { return s.attempt == 2; });
  }

  // A journaled sample must be a pose of this plan, measured where it was planned.
  void check_resumed(const ScanSample& s) const {
    const auto& poses = sp_->plan.poses;
    const auto p = std::find_if(poses.begin(), poses.end(), [&](const PlannedPose& q) { return q.index == s.index; });
    if (p == poses.end())
      throw brdf::InputError(journal_path_.string() + ": sample index " + std::to_string(s.index) + " is no pose of the plan");
    for (std::size_t a = 0; a < cfg_.axes.size(); ++a)
      if (std::abs(s.planned_axes[a] - p->pose.axes[a]) > 1e-5)
        throw brdf::InputError(journal_path_.string() + ": sample " + std::to_string(s.index) + ": axes/" + cfg_.axes[a].name + " = " +
                               std::to_string(s.planned_axes[a]) + ", the plan's pose has " + std::to_string(p->pose.axes[a]));
  }

  void keep_frame(const hw::Frame& f) {
    if (!request_.raw_frames) return;
    char name[64];
    std::snprintf(name, sizeof name, "%s-%03d-%d.pgm", frame_kind_, frame_sample_, frame_no_++);
    brdf::write_output_file(o_.folder / "frames" / name, pgm(f), "raw frame");
  }

  ScanHooks hooks() {
    ScanHooks h;
    h.done = done_;
    h.stop_requested = [&] { return control_.stop_requested(); };
    h.on_stage = [&](const std::string& s) {
      frame_kind_ = s == "calibrating" ? "tile" : "sample";
      progress_.elapsed_s = dev_.clock->now_s() - t_start_;
      if (s == "preparing") progress_.left_s = preparation_s_ + time_left_s();
      if (s != "measuring" || progress_.stage != "measuring") emit(s);
    };
    h.on_step = [&](const std::string& step, double step_left_s, double preparation_left_s) {
      progress_.step = step;
      progress_.step_left_s = step_left_s;
      progress_.elapsed_s = dev_.clock->now_s() - t_start_;
      progress_.left_s = preparation_left_s + time_left_s();
      emit("preparing");
    };
    h.before_pose = [&](int k, int, const PlannedPose& p) { return before_pose(k, p); };
    h.on_sample = [&](const ScanSample& s) { on_sample(s); };
    if (qc_)
      h.enough = [&] {
        const bool enough = qc_->update(brdf_samples(measured_), static_cast<int>(measured_.size()) >= out_.samples_total);
        if (qc_->assessed_samples() > 0)
          progress_.qc = {{"verdict", brdf::qc::to_string(qc_->verdict())}, {"samples", qc_->assessed_samples()}};
        return enough;
      };
    h.remeasure = [&] { return disagreeing(); };
    return h;
  }

  // The planning stage's steps (StageTimer stages plan.*) as they begin.
  void planning_step(const std::string& stage) {
    static const std::pair<const char*, const char*> kSteps[] = {
        {"plan.cache", "plan cache"}, {"plan.mask", "reachable cells"}, {"plan.directions", "optimising directions"}, {"plan.tour", "tour"}};
    for (const auto& [name, step] : kSteps)
      if (stage == name) {
        std::lock_guard lock(planning_mutex_);
        progress_.step = step;
        progress_.step_left_s.reset();
        if (stage == "plan.directions") directions_start_ = std::chrono::steady_clock::now();
        emit("planning");
      }
  }

  // After each of the optimiser's restarts (from its threads): the rest extrapolated from those ended.
  void optimiser_progress(int ended, int restarts) {
    std::lock_guard lock(planning_mutex_);
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - directions_start_).count();
    progress_.step = "optimising directions";
    progress_.step_left_s = ended > 0 ? elapsed_s / ended * (restarts - ended) : 0.0;
    progress_.left_s = *progress_.step_left_s + preparation_s_;
    emit("planning");
  }

  // Planned time of the poses not yet measured (moves, settle, the planning exposure); 0 before the plan.
  double time_left_s() const {
    if (!sp_) return 0;
    double t = 0;
    for (const auto& p : sp_->plan.poses)
      if (!done_.count(p.index)) t += p.move_time_s + cfg_.measurement.settle_s + cfg_.measurement.planning_exposure_s;
    return t;
  }

  bool before_pose(int k, const PlannedPose& p) {
    frame_sample_ = p.index;
    frame_no_ = 0;
    progress_.done = k;
    progress_.pose = axes_json(cfg_, p.pose.axes);
    progress_.elapsed_s = dev_.clock->now_s() - t_start_;
    progress_.left_s = time_left_s();
    emit("measuring");
    return control_.checkpoint([&](bool paused) { emit(paused ? "paused" : "measuring"); });
  }

  void on_sample(const ScanSample& measured_sample) {
    const nlohmann::json line = sample_json(cfg_, measured_sample);
    journal_->append(line);
    // The scan goes on with the sample as journaled (directions in degrees, values as written), the
    // form a resume reads back: resumed or not, the reconstruction sees the same numbers to the bit.
    const ScanSample back = sample_from_json(cfg_, line, static_cast<int>(sp_->directions.size()), journal_path_.string());
    ScanSample s = measured_sample;
    s.planned = back.planned;
    s.measured = back.measured;
    s.value.f = back.value.f;
    s.value.sigma = back.value.sigma;
    progress_.pose = nullptr;
    progress_.sample = line;
    struct Once {
      nlohmann::json& sample;
      ~Once() { sample = nullptr; }
    } once{progress_.sample};
    if (s.attempt == 2) {
      remeasured_.push_back(s);
      emit("measuring");
      return;
    }
    measured_.push_back(s);
    done_.insert(s.index);
    progress_.done = static_cast<int>(done_.size());
    progress_.last_exposure_s = s.signal.exposure_time_s;
    progress_.elapsed_s = dev_.clock->now_s() - t_start_;
    progress_.left_s = time_left_s();
    emit("measuring");
  }

  // Samples whose values disagree with the rest beyond their uncertainty are measured once more.
  std::vector<int> disagreeing() {
    std::vector<int> again;
    try {
      const brdf::Reconstruction r = brdf::reconstruct(model_, brdf_samples(measured_), ro_);
      for (const auto& x : r.rejected()) {
        const int index = measured_[static_cast<std::size_t>(x.index)].index;
        if (std::none_of(remeasured_.begin(), remeasured_.end(), [&](const ScanSample& m) { return m.index == index; }))
          again.push_back(index);
      }
    } catch (const brdf::InputError& e) {
      spdlog::warn("scan {}: no outlier check before parking: {}", o_.scan_id, e.what());
    }
    for (int i : again) spdlog::info("scan {}: sample {} disagrees with the others; measuring it once more", o_.scan_id, i);
    return again;
  }

  // The measured samples by plan index, each second measurement in place of its first (which
  // disagreed with the rest).
  std::vector<ScanSample> final_samples() {
    std::sort(measured_.begin(), measured_.end(), [](const ScanSample& a, const ScanSample& b) { return a.index < b.index; });
    std::vector<ScanSample> f = measured_;
    for (auto& s : f)
      for (const auto& m : remeasured_)
        if (m.index == s.index) {
          first_rgb_[s.index] = s.value.f;
          s = m;
        }
    return f;
  }

  nlohmann::json samples_json() const {
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& s : final_samples_) {
      nlohmann::json j = sample_json(cfg_, s);
      if (const auto it = first_rgb_.find(s.index); it != first_rgb_.end()) j["first_rgb"] = it->second;
      if (truth_) j["truth_rgb"] = truth_->eval(s.measured);
      j["resumed"] = std::any_of(resumed_.begin(), resumed_.end(), [&](const ScanSample& r) { return r.index == s.index; });
      samples.push_back(std::move(j));
    }
    return samples;
  }

  // recovered: faults the scan went on after; fatal: the one that ended it (null when none did).
  nlohmann::json faults_json(const ScanResult& scan) const {
    nlohmann::json outages = nlohmann::json::array();
    for (const auto& g : scan.motion.outages) outages.push_back({{"device", g.device}, {"gone_s", g.gone_s}});
    nlohmann::json f = {{"recovered", scan.motion.recovered}, {"fatal", scan.error ? nlohmann::json(*scan.error) : nlohmann::json()},
                        {"outages", outages}, {"frames_retried", scan.frames_retried},
                        {"measurements_retried", scan.measurements_retried}};
    if (dev_.sim_world) f["injected"] = dev_.sim_world->faults().injected();
    if (auto cs = dev_.camera->stats()) f["camera"] = camera_stats_json(*cs);
    return f;
  }

  // Against the ground truth: this scan's error and that of noise-free samples of the truth at the
  // same directions; the rendered-image error (the paper's Fig. 2 spheres) and its floor.
  void truth_errors(const brdf::ReconstructedMaterial& rm, const brdf::RenderOptions& ropt, std::optional<brdf::Image>* rec_image,
                    std::optional<brdf::Image>* truth_image) {
    std::optional<StageTimer::Scope> stage(std::in_place, &timer_, "truth.errors");
    const brdf::Material* tm = truth_.get();
    const brdf::TestMaterial test = brdf::prepare_test_materials(model_, std::span<const brdf::Material* const>(&tm, 1)).front();
    std::vector<brdf::Sample> ideal;
    for (const auto& s : final_samples_) ideal.push_back({s.measured, truth_->eval(s.measured), std::nullopt});
    const brdf::Reconstruction rec_ideal = brdf::reconstruct(model_, ideal, ro_);
    const Eigen::Vector3d e = brdf::mapped_rmse(model_, test, rec_->coefficients());
    const Eigen::Vector3d e0 = brdf::mapped_rmse(model_, test, rec_ideal.coefficients());
    out_.mapped_rmse = e.mean();
    out_.mapped_rmse_noise_free = e0.mean();
    nlohmann::json& t = out_.json["truth"];
    t = {{"mapped_rmse", e.mean()},
         {"mapped_rmse_noise_free", e0.mean()},
         {"mapped_rmse_rgb", {e[0], e[1], e[2]}},
         {"mapped_rmse_noise_free_rgb", {e0[0], e0[1], e0[2]}}};
    stage.emplace(&timer_, "truth.renderings");
    *rec_image = brdf::render_sphere(rm, ropt);
    *truth_image = brdf::render_sphere(*truth_, ropt);
    const brdf::ImageDifference d = brdf::image_difference(**rec_image, **truth_image);
    out_.image_max_levels = d.max_levels;
    stage.emplace(&timer_, "truth.floor");
    // The floor: the truth's projection onto all the model's components rendered the same way, the best
    // any reconstruction with this model can look (the model's span and the MERL grid near the horizon).
    const brdf::Reconstruction projected = brdf::projection_reconstruction(model_, test);
    const brdf::ImageDifference f =
        brdf::image_difference(brdf::render_sphere(brdf::ReconstructedMaterial("projection", projected), ropt), **truth_image);
    t["image"] = {{"size_px", ropt.size_px}, {"mean_levels", d.mean_levels}, {"max_levels", d.max_levels},
                  {"fraction_over_4", d.fraction_over_4},
                  {"floor", {{"mean_levels", f.mean_levels}, {"max_levels", f.max_levels}, {"fraction_over_4", f.fraction_over_4}}}};
    ScanFigures fig;
    fig.n = static_cast<int>(final_samples_.size());
    fig.mapped_rmse = e.mean();
    fig.floor_mapped_rmse = brdf::mapped_rmse(model_, test, projected.coefficients()).mean();
    fig.rendering_mean_levels = d.mean_levels;
    fig.rendering_max_levels = d.max_levels;
    fig.floor_mean_levels = f.mean_levels;
    t["mapped_rmse_floor"] = fig.floor_mapped_rmse;
    out_.json["reading"] = scan_reading(fig, o_.expected ? o_.expected(fig.n) : std::nullopt);
  }

  void renderings(const brdf::ReconstructedMaterial& rm, const brdf::RenderOptions& ropt, const std::optional<brdf::Image>& rec_image,
                  const std::optional<brdf::Image>& truth_image) {
    std::optional<StageTimer::Scope> stage(std::in_place, &timer_, "renderings.png");
    const auto b = rec_image ? *rec_image : brdf::render_sphere(rm, ropt);
    brdf::write_png(o_.folder / "reconstruction.png", b);
    nlohmann::json files = {"reconstruction.png"};
    if (truth_) {
      const auto& a = *truth_image;
      brdf::write_png(o_.folder / "truth.png", a);
      // Labelled through gnuplot; without it, the two side by side (truth left) unlabelled.
      std::string why;
      if (!labelled_pair(o_.folder / "truth.png", "truth", o_.folder / "reconstruction.png", "reconstruction", 2 * a.width + 8,
                         a.height + 36, o_.folder / "comparison.png", &why)) {
        spdlog::warn("scan {}: comparison.png without labels: {}", o_.scan_id, why);
        brdf::write_png(o_.folder / "comparison.png", brdf::side_by_side({a, b}));
      }
      files.push_back("truth.png");
      files.push_back("comparison.png");
    }
    stage.emplace(&timer_, "renderings.inplane_plot");
    std::string why;
    if (inplane_plot(rm, truth_.get(), o_.folder / "inplane.png", &why)) files.push_back("inplane.png");
    else out_.json["renderings_skipped"] = "inplane.png: " + why;
    out_.json["renderings"] = files;
  }

  void qc_verdict() {
    qc_->update(brdf_samples(final_samples_), true);
    out_.qc_verdict = brdf::qc::to_string(qc_->verdict());
    progress_.qc = {{"verdict", *out_.qc_verdict}, {"samples", qc_->assessed_samples()}};
    nlohmann::json& q = out_.json["qc"];
    q = qc_->report(out_.samples_total);
    std::string why;
    const std::string date = brdf::utc_now_iso();
    const std::string caption = "part " + request_.name + ", reference " + request_.qc->reference +
                                (request_.operator_name.empty() ? std::string() : ", operator " + request_.operator_name) + ", " + date;
    if (qc_->plot(o_.folder / "qc.png", &why, caption)) q["plot"] = "qc.png";
    else q["plot_skipped"] = why;
    q["stopped_because"] = qc_stop_reason(q);
    if (const std::string advice = qc_advice(q); !advice.empty()) q["advice"] = advice;
    q["reports"] = {"qc-report.html", "qc-report.csv"};
    write_qc_reports(o_.folder, out_.json, date);
  }

  ScanSession& session_;
  const ScanRequest& request_;
  JobControl& control_;
  const ScanJobOptions& o_;
  const GantryConfig& cfg_;
  const brdf::Model& model_;
  Devices& dev_;
  const std::filesystem::path journal_path_;
  brdf::ReconstructionOptions ro_;
  ScanProgress progress_;
  double preparation_s_ = 0;  // Scanner::preparation_estimate() when the scan began [gantry s]
  std::mutex planning_mutex_;  // the optimiser tells its progress from its threads
  std::chrono::steady_clock::time_point directions_start_;
  ScanReport out_;
  std::shared_ptr<const brdf::Material> truth_;
  std::unique_ptr<QcEvaluator> qc_;
  const ScanPlan* sp_ = nullptr;
  ScanSession::PlanSource plan_source_ = ScanSession::PlanSource::computed;
  std::vector<ScanSample> resumed_, remeasured_, measured_, final_samples_;
  std::map<int, std::array<double, 3>> first_rgb_;
  std::set<int> done_;
  JournalWriter* journal_ = nullptr;
  double t_start_ = 0;
  int frame_no_ = 0, frame_sample_ = -1;
  const char* frame_kind_ = "sample";  // "tile" while calibrating
  std::optional<brdf::Reconstruction> rec_;
  StageTimer timer_;
};

}  // namespace

ScanState stopped_status(StopKind k) {
  return k == StopKind::estop ? ScanState::stopped : k == StopKind::shutdown ? ScanState::interrupted : ScanState::aborted;
}

void remove_leftovers(const std::filesystem::path& folder) {
  const int files = brdf::remove_temporary_outputs(folder), plots = remove_plot_scratch(folder);
  if (files + plots) spdlog::info("{}: removed {} temporary file(s) and {} plot folder(s) of a write that was killed", folder.string(), files, plots);
}

nlohmann::json to_json(const ScanProgress& p) {
  nlohmann::json j = {{"scan", p.scan},       {"stage", p.stage},         {"samples_done", p.done},
                      {"samples_total", p.total}, {"pose", p.pose},       {"elapsed_s", p.elapsed_s},
                      {"time_left_s", p.left_s}};
  j["last_exposure_s"] = p.last_exposure_s ? nlohmann::json(*p.last_exposure_s) : nlohmann::json(nullptr);
  if (!p.step.empty()) j["step"] = p.step;
  if (p.step_left_s) j["step_left_s"] = *p.step_left_s;
  if (!p.sample.is_null()) j["sample"] = p.sample;
  if (!p.qc.is_null()) j["qc"] = p.qc;
  return j;
}

ScanReport run_scan_job(ScanSession& session, const ScanRequest& request, JobControl& control, const ScanJobOptions& o) {
  validate(request);
  ScanJob job(session, request, control, o);
  if (auto stopped = job.plan()) return *stopped;
  job.prepare();
  const ScanResult scan = job.measure();
  job.report(scan);
  if (auto ended = job.end_if_incomplete(scan)) return *ended;
  if (auto stopped = job.reconstruct()) return *stopped;
  return job.results();
}

}  // namespace gantry::daemon
