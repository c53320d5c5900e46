#include "gantryd/engine/qc_job.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "base/input_file.h"
#include "base/units.h"
#include "brdf/dirs_file.h"
#include "brdf/instrument_geometry.h"
#include "brdf/rusinkiewicz.h"
#include "gantryd/engine/plot.h"
#include "gantryd/formats/scan_folder.h"
#include "qc/difference_scale.h"

namespace gantry::daemon {

namespace qc = brdf::qc;

namespace {

// The reference kinds as report.json names them.
std::string kind_name(QcReference::Kind k) { return k == QcReference::Kind::scan ? "scan" : "material"; }


nlohmann::json lab_json(const qc::Figures& f) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& l : f.lab) a.push_back({l.L, l.a, l.b});
  return a;
}

nlohmann::json figures_json(const qc::Figures& f) {
  return {{"lab", lab_json(f)}, {"gloss_gu", f.gloss_gu}};
}

// Angles of incidence and exitance and between light and view: the configuration up to a rotation about
// the normal (isotropy), unlike (theta_h, theta_d, phi_d), whose phi_d jumps near theta_h = 0.
std::array<double, 3> invariants(const brdf::HalfDiff& hd) {
  const brdf::LightView lv = brdf::to_light_view(hd);
  return {std::acos(std::clamp(lv.light.z(), -1.0, 1.0)), std::acos(std::clamp(lv.view.z(), -1.0, 1.0)),
          std::acos(std::clamp(lv.light.dot(lv.view), -1.0, 1.0))};
}

// Largest angle between two configurations, light and view swapped where closer (reciprocity).
double configuration_distance_rad(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double same = std::max({std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
  const double swapped = std::max({std::abs(a[0] - b[1]), std::abs(a[1] - b[0]), std::abs(a[2] - b[2])});
  return std::min(same, swapped);
}

// Before the plan's last sample (and a scan reference's), "no difference where both are known" is not
// conformity: the part is unknown at the directions still to measure. Its passes are undecided.
void hold_passes(qc::Assessment& a) {
  bool fail = false;
  for (auto& c : a.criteria) {
    if (c.state == qc::Verdict::pass) c.state = qc::Verdict::undecided;
    fail = fail || c.state == qc::Verdict::fail;
  }
  a.verdict = fail ? qc::Verdict::fail : qc::Verdict::undecided;
}

nlohmann::json criterion_json(const qc::Criterion& c) {
  nlohmann::json j = {{"name", c.name}, {"value", c.value}, {"low", c.low}, {"high", c.high}, {"state", qc::to_string(c.state)}};
  j["tolerance"] = c.tolerance ? nlohmann::json(*c.tolerance) : nlohmann::json(nullptr);
  j["margin"] = c.margin() ? nlohmann::json(*c.margin()) : nlohmann::json(nullptr);
  return j;
}

}  // namespace

double default_model_residual(const brdf::Model& model) {
  // The held-out projection RMSE at the most components, when the model was trained with a holdout.
  double sum = 0;
  int n = 0;
  for (const auto& h : model.info().holdout)
    if (!h.rmse_by_k.empty())
      for (double v : h.rmse_by_k.back()) {
        sum += v;
        ++n;
      }
  return n ? sum / n : kDefaultModelResidual;
}

QcReference scan_reference(const std::filesystem::path& folder, const std::string& spec, const TruthResolver& resolve) {
  const auto file = folder / "samples.json";
  QcReference r;
  r.spec = spec;
  r.kind = QcReference::Kind::scan;
  r.name = spec;
  r.samples = brdf::read_samples(file);
  if (r.samples.empty()) throw brdf::InputError(file.string() + ": no samples (the reference scan measured nothing)");
  const auto report = folder / "report.json";
  if (resolve && std::filesystem::is_regular_file(report)) {
    try {
      if (const auto spec = simulated_material_spec(brdf::read_json_input(report, "reference scan report"), report.string()))
        r.truth = resolve(*spec);
    } catch (const brdf::InputError& e) {
      spdlog::warn("qc: the reference's simulated truth is not shown: {}", e.what());
      r.truth = nullptr;
    }
  }
  return r;
}

QcReference material_reference(const std::string& spec, std::shared_ptr<const brdf::Material> material) {
  QcReference r;
  r.spec = spec;
  r.kind = QcReference::Kind::material;
  r.name = material->name();
  r.material = std::move(material);
  return r;
}

QcEvaluator::QcEvaluator(const qc::Predictor& p, const QcRequest& q, QcReference ref, brdf::Pipeline pipeline,
                         const brdf::Material* truth)
    : predictor_(p), q_(q), ref_(std::move(ref)), pipeline_(pipeline) {
  posterior_.members = q_.members;
  posterior_.seed = q_.seed;
  posterior_.model_residual = q_.model_residual.value_or(default_model_residual(p.model()));
  const std::size_t members = static_cast<std::size_t>(q_.members);
  if (ref_.kind == QcReference::Kind::scan) {
    try {
      reference_reconstruction_ = brdf::reconstruct(p.model(), ref_.samples, reference_options(false));
      reference_ = reference_ensemble(*reference_reconstruction_, false);
    } catch (const brdf::InputError& e) {
      throw RequestError("qc/reference", "scan " + ref_.spec + ": " + e.what());
    }
    for (const auto& s : ref_.samples) reference_invariants_.push_back(invariants(s.direction));
  } else {
    reference_ = qc::exact_ensemble(qc::figures_of(*ref_.material, p.design()), members);
  }
  if (truth) truth_ = qc::figures_of(*truth, p.design());
  const brdf::Material* ref_truth = ref_.kind == QcReference::Kind::material ? ref_.material.get() : ref_.truth.get();
  if (truth && ref_truth) {
    reference_truth_ = qc::figures_of(*ref_truth, p.design());
    truth_assessment_ = qc::assess(qc::exact_ensemble(*truth_, members), qc::exact_ensemble(*reference_truth_, members), q_.tolerances);
  }
}

brdf::ReconstructionOptions QcEvaluator::reference_options(bool exact) const {
  brdf::ReconstructionOptions o;
  o.pipeline = pipeline_;
  o.reject_outliers = !exact;
  o.covariance = false;  // the ensemble draws its own posterior
  return o;
}

qc::Ensemble QcEvaluator::reference_ensemble(std::span<const brdf::Sample> samples, bool exact) const {
  return reference_ensemble(brdf::reconstruct(predictor_.model(), samples, reference_options(exact)), exact);
}

qc::Ensemble QcEvaluator::reference_ensemble(const brdf::Reconstruction& r, bool exact) const {
  qc::PosteriorOptions ref_posterior = posterior_;
  ref_posterior.noise_stream = 1;  // the part's is 0
  ref_posterior.draw_noise = !exact;
  return qc::ensemble(predictor_, r, ref_posterior);
}

std::vector<brdf::Sample> QcEvaluator::reference_values_at(std::span<const brdf::Sample> part) const {
  std::vector<brdf::Sample> out;
  out.reserve(part.size());
  for (const auto& s : part) out.push_back({s.direction, reference_reconstruction_->eval(s.direction), std::nullopt});
  return out;
}

std::optional<std::vector<brdf::Sample>> QcEvaluator::reference_at(std::span<const brdf::Sample> part) const {
  std::vector<bool> used(ref_.samples.size(), false);
  std::vector<brdf::Sample> out;
  for (const auto& s : part) {
    const auto a = invariants(s.direction);
    std::size_t best = used.size();
    double best_rad = kSameDirectionRad;
    for (std::size_t j = 0; j < used.size(); ++j) {
      const double d = configuration_distance_rad(a, reference_invariants_[j]);
      if (!used[j] && d <= best_rad) {
        best = j;
        best_rad = d;
      }
    }
    if (best == used.size()) return std::nullopt;
    used[best] = true;
    out.push_back(ref_.samples[best]);
  }
  return out;
}

std::vector<brdf::Sample> QcEvaluator::material_at(std::span<const brdf::Sample> part) const {
  std::vector<brdf::Sample> out;
  out.reserve(part.size());
  for (const auto& s : part) out.push_back({s.direction, ref_.material->eval(s.direction), s.sigma});
  return out;
}

bool QcEvaluator::update(std::span<const brdf::Sample> samples, bool last_look) {
  const int n = static_cast<int>(samples.size());
  // A look at the same samples again only when it is now the last (a scan that ended with poses left).
  if (n < q_.min_samples || (n == assessed_samples() && (last_look_ || !last_look))) return false;
  if (n == assessed_samples()) steps_.pop_back();
  last_look_ = last_look;
  brdf::ReconstructionOptions o;
  o.pipeline = pipeline_;
  o.covariance = false;  // the ensemble draws its own posterior
  const brdf::Reconstruction r = brdf::reconstruct(predictor_.model(), samples, o);
  same_directions_.reset();
  const bool scan = ref_.kind == QcReference::Kind::scan;
  // A material's own values are exact: no outlier check, no noise drawn.
  const auto same = scan ? reference_at(samples) : std::optional(material_at(samples));
  // How far the part's shape is from the reference's where both are known: a scan's samples there (or
  // its whole reconstruction's values), a material's values without noise.
  std::vector<brdf::Sample> compared = same ? *same : reference_values_at(samples);
  if (!scan)
    for (auto& c : compared) c.sigma.reset();
  qc::PosteriorOptions part_posterior = posterior_;
  part_posterior.difference_scale = qc::difference_scale(predictor_.model(), samples, compared);
  part_ = qc::ensemble(predictor_, r, part_posterior);
  difference_scale_ = part_posterior.difference_scale;
  try {
    if (same) {
      qc::Ensemble e = reference_ensemble(*same, !scan);
      last_ = qc::assess(*part_, e, q_.tolerances);
      same_directions_ = std::move(e);
      if (!last_look || (scan && same->size() < ref_.samples.size())) hold_passes(*last_);
    }
  } catch (const brdf::InputError& e) {
    spdlog::warn("qc: the reference at the part's {} directions does not reconstruct ({}); compared with the whole reference", n, e.what());
  }
  if (!same_directions_) last_ = qc::assess(*part_, reference_, q_.tolerances);
  Step s;
  s.samples = n;
  s.reference_samples = compared_samples(n);
  s.verdict = last_->verdict;
  for (const auto& c : last_->criteria)
    if (c.tolerance && c.state == qc::Verdict::undecided) s.undecided.push_back(c.name);
  steps_.push_back(std::move(s));
  if (!q_.early_stop || last_->verdict == qc::Verdict::undecided || static_cast<int>(steps_.size()) < q_.confirm) return false;
  for (auto it = steps_.rbegin(); it != steps_.rbegin() + q_.confirm; ++it)
    if (it->verdict != last_->verdict) return false;
  return true;
}

qc::Verdict QcEvaluator::verdict() const { return last_ ? last_->verdict : qc::Verdict::undecided; }

nlohmann::json QcEvaluator::report(int samples_planned) const {
  nlohmann::json j;
  j["reference"] = {{"spec", ref_.spec}, {"kind", kind_name(ref_.kind)}, {"name", ref_.name}};
  if (ref_.kind == QcReference::Kind::scan) j["reference"]["samples"] = ref_.samples.size();
  j["tolerances"] = to_json(q_.tolerances);
  j["early_stop"] = q_.early_stop;
  j["uncertainty"] = {{"model_residual", posterior_.model_residual}, {"members", posterior_.members}, {"seed", posterior_.seed},
                      {"coverage", q_.tolerances.coverage}, {"difference_scale", difference_scale_}};
  j["min_samples"] = q_.min_samples;
  j["confirm"] = q_.confirm;
  j["verdict"] = qc::to_string(verdict());
  j["samples_used"] = assessed_samples();
  j["samples_planned"] = samples_planned;
  j["stopped_early"] = assessed_samples() < samples_planned && verdict() != qc::Verdict::undecided;
  j["aspecular_deg"] = qc::kAspecularDeg;
  nlohmann::json angles = nlohmann::json::array();
  for (const auto& g : qc::kGlossGeometries) angles.push_back(g.angle_deg);
  j["gloss_angles_deg"] = angles;
  j["reference_figures"] = figures_json(compared().estimate);
  j["reference_samples_compared"] = compared_samples(assessed_samples());
  if (ref_.kind == QcReference::Kind::material) j["reference_exact_figures"] = figures_json(reference_.estimate);
  if (last_) {
    j["figures"] = figures_json(part_->estimate);
    nlohmann::json c = nlohmann::json::array();
    for (const auto& x : last_->criteria) c.push_back(criterion_json(x));
    j["criteria"] = c;
  } else {
    j["figures"] = nullptr;
    j["criteria"] = nlohmann::json::array();
  }
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : steps_)
    steps.push_back({{"samples", s.samples}, {"reference_samples", s.reference_samples}, {"verdict", qc::to_string(s.verdict)},
                     {"undecided", s.undecided}});
  j["steps"] = steps;
  if (truth_) {
    j["truth"] = {{"figures", figures_json(*truth_)}};
    if (truth_assessment_) {
      j["truth"]["reference_figures"] = figures_json(*reference_truth_);
      j["truth"]["verdict"] = qc::to_string(truth_assessment_->verdict);
      nlohmann::json c = nlohmann::json::array();
      for (const auto& x : truth_assessment_->criteria) c.push_back(criterion_json(x));
      j["truth"]["criteria"] = c;
    }
  }
  return j;
}

namespace {
// Text for a double-quoted gnuplot string shown as typed (noenhanced): backslashes and double quotes escaped, no control characters.
std::string gnuplot_text(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20) continue;
    if (c == '\\' || c == '"') o += '\\';
    o += c;
  }
  return o;
}
}  // namespace

bool QcEvaluator::plot(const std::filesystem::path& png, std::string* why, const std::string& caption) const {
  if (!last_) {
    *why = "no assessment (fewer samples than min_samples)";
    return false;
  }
  const qc::Figures& s = part_->estimate;
  const qc::Figures& r = compared().estimate;
  std::string colour = "# aspecular_deg L a b L_ref a_ref b_ref dE00 dE00_low dE00_high tolerance\n";
  for (std::size_t k = 0; k < qc::kAspecularDeg.size(); ++k) {
    const qc::Criterion& c = last_->criteria[k];
    char line[256];
    std::snprintf(line, sizeof line, "%g %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %s\n", qc::kAspecularDeg[k], s.lab[k].L,
                  s.lab[k].a, s.lab[k].b, r.lab[k].L, r.lab[k].a, r.lab[k].b, c.value, c.low, c.high,
                  c.tolerance ? std::to_string(*c.tolerance).c_str() : "NaN");
    colour += line;
  }
  std::string gloss = "# index angle_deg sample_gu reference_gu low_gu high_gu tolerance_gu\n";
  for (std::size_t g = 0; g < qc::kGlossGeometries.size(); ++g) {
    const qc::Criterion& c = last_->criteria[qc::kAspecularDeg.size() + g];
    const double sign = s.gloss_gu[g] >= r.gloss_gu[g] ? 1.0 : -1.0;
    char line[256];
    std::snprintf(line, sizeof line, "%zu %g %.4f %.4f %.4f %.4f %s\n", g, qc::kGlossGeometries[g].angle_deg, s.gloss_gu[g],
                  r.gloss_gu[g], r.gloss_gu[g] + sign * c.low, r.gloss_gu[g] + sign * c.high,
                  c.tolerance ? std::to_string(*c.tolerance).c_str() : "NaN");
    gloss += line;
  }
  PlotFiles f;
  f.data.push_back({"colour.dat", colour});
  f.data.push_back({"gloss.dat", gloss});
  std::string title = std::string("QC: ") + qc::to_string(verdict()) + " after " + std::to_string(assessed_samples()) +
                      " samples (reference " + kind_name(ref_.kind) + ")";
  title = gnuplot_text(title);
  if (!caption.empty()) title += "\\n" + gnuplot_text(caption);  // gnuplot's line break
  f.script =
      "set terminal pngcairo size 1500,900 font ',10'\nset output 'plot.png'\n"
      "set multiplot layout 2,3 title \"" + title + "\" noenhanced\nset grid\nset xlabel 'aspecular angle [deg]'\nset xrange [-25:120]\n"
      "set key below horizontal\n"
      "set title 'L*'\nplot 'colour.dat' u 1:2 w lp lw 2 pt 7 t 'sample', '' u 1:5 w lp dt 2 pt 6 t 'reference'\n"
      "set title 'a*'\nplot 'colour.dat' u 1:3 w lp lw 2 pt 7 t 'sample', '' u 1:6 w lp dt 2 pt 6 t 'reference'\n"
      "set title 'b*'\nplot 'colour.dat' u 1:4 w lp lw 2 pt 7 t 'sample', '' u 1:7 w lp dt 2 pt 6 t 'reference'\n"
      "set title 'CIEDE2000 against the reference'\nset key top right opaque box\nset yrange [0:*]\n"
      "plot 'colour.dat' u 1:(0):11 w filledcurves fs transparent solid 0.5 lc rgb '#c8e6c9' t 'tolerance', "
      "'' u 1:8:9:10 w yerrorlines lw 2 pt 7 lc rgb 'black' t 'dE00 (interval)'\n"
      "set title 'Gloss (ASTM D523)'\nset xlabel 'geometry'\nset xrange [-0.5:2.5]\nset xtics ('20 deg' 0, '60 deg' 1, '85 deg' 2)\n"
      "set ylabel 'GU'\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset key top left opaque box\n"
      "plot 'gloss.dat' u 1:4:(0.3) w boxes fs solid 0.3 lc rgb 'gray' t 'reference', "
      "'' u 1:4:($4-$7 < 0 ? 0 : $4-$7):($4+$7) w yerrorbars pt 0 lc rgb '#2e7d32' t 'tolerance', "
      "'' u 1:3:($5 < 0 ? 0 : $5):6 w yerrorbars pt 7 ps 2 lc rgb 'black' t 'sample (interval)'\n"
      "unset multiplot\n";
  return run_gnuplot(f, png, why);
}

}  // namespace gantry::daemon
