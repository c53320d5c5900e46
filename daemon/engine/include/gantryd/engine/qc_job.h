#pragma once
// The QC part of a scan job (docs/qc.md): the golden reference, the assessment after each sample, the
// early stop, and the report's "qc" object with its plot (qc.png).
#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/units.h"
#include "brdf/material.h"
#include "brdf/reconstruction.h"
#include "gantryd/formats/scan_request.h"
#include "qc/prediction.h"
#include "qc/verdict.h"

namespace gantry::daemon {

struct QcReference {
  std::string spec;
  enum class Kind { material, scan } kind = Kind::material;  // a material known exactly | a scan's samples
  std::string name;
  std::shared_ptr<const brdf::Material> material;    // kind material
  std::vector<brdf::Sample> samples;                 // kind scan: reconstructed with the job's model
  // The reference's ground truth when known: the material itself, or a simulated reference scan's.
  std::shared_ptr<const brdf::Material> truth;
};

// s_r of qc/prediction.h: the model's held-out projection RMSE when its file records one, else
// kDefaultModelResidual (the MERL model's held-out projection error, docs/accuracy.md).
inline constexpr double kDefaultModelResidual = 0.04;
// Two samples measure the same direction when incidence, exitance and the angle between light and
// view all agree within this (the gantry's pose noise is 0.01-0.02 deg, config/sim.json).
inline constexpr double kSameDirectionRad = brdf::deg_to_rad(0.5);
double default_model_residual(const brdf::Model& model);

// An earlier scan's folder as a reference: its samples.json (InputError naming the file). When its
// report.json says the scan was simulated, `resolve` opens that material as the reference's truth
// (a material that no longer opens leaves the truth unknown).
using TruthResolver = std::function<std::shared_ptr<const brdf::Material>(const std::string& spec)>;
QcReference scan_reference(const std::filesystem::path& folder, const std::string& spec, const TruthResolver& resolve = {});
// A material known exactly as the reference (an analytic spec or a material file, opened by the caller).
QcReference material_reference(const std::string& spec, std::shared_ptr<const brdf::Material> material);

class QcEvaluator {
 public:
  // `truth`: the simulated part's ground truth (may be null). With the reference's truth known too,
  // the report adds the verdict of the two truths (what a perfect instrument would decide).
  QcEvaluator(const brdf::qc::Predictor& p, const QcRequest& q, QcReference ref, brdf::Pipeline pipeline,
              const brdf::Material* truth);

  // Assesses the part from its samples so far (no verdict below min_samples). True when measuring can
  // stop: early stop is on and the last `confirm` looks gave the same decided verdict (one look's
  // guard band holds at its coverage, and a verdict seen at one look of many can be a chance excursion).
  // The part is compared with the reference at its own directions, paired in its order: a scan's
  // samples there (each within kSameDirectionRad), a material's values there (known without noise).
  // The two posteriors then rest on the same directions, so what no sample constrains, and what the
  // model cannot follow, cancels: the comparison is differential, as against a physical standard.
  // What does not cancel, the misfit of the difference itself for a part whose shape differs, is
  // added back by the difference scale (qc/difference_scale.h; the report's uncertainty section).
  // A fail decides at any look; a pass only at `last_look` (the plan's last sample) and, against a
  // scan, with all its samples paired. A scan measured along other directions is compared whole.
  bool update(std::span<const brdf::Sample> samples, bool last_look);
  int assessed_samples() const { return steps_.empty() ? 0 : steps_.back().samples; }
  brdf::qc::Verdict verdict() const;
  // The report's "qc" object.
  nlohmann::json report(int samples_planned) const;
  // L*, a*, b* and CIEDE2000 against aspecular angle (sample and reference, the tolerance band) and the
  // gloss values beside the reference's.
  // `caption`: who and what, under the title (part, reference, operator, date).
  bool plot(const std::filesystem::path& png, std::string* why, const std::string& caption = {}) const;

 private:
  struct Step {
    int samples = 0;
    int reference_samples = 0;  // reference directions in the comparison (0: the exact material, unpaired)
    brdf::qc::Verdict verdict = brdf::qc::Verdict::undecided;
    std::vector<std::string> undecided;
  };
  const brdf::qc::Predictor& predictor_;
  QcRequest q_;
  QcReference ref_;
  brdf::Pipeline pipeline_;
  brdf::qc::PosteriorOptions posterior_;
  brdf::qc::Ensemble reference_;
  std::optional<brdf::Reconstruction> reference_reconstruction_;  // a scan's, of all its samples
  double difference_scale_ = 0;                                    // the last look's (qc/difference_scale.h)
  std::vector<std::array<double, 3>> reference_invariants_;  // per reference sample: theta_i, theta_o, angle(l, v)
  std::optional<brdf::qc::Ensemble> same_directions_;        // the reference at the last look's directions
  bool last_look_ = false;
  std::optional<brdf::qc::Figures> truth_, reference_truth_;
  std::optional<brdf::qc::Assessment> truth_assessment_;
  std::optional<brdf::qc::Ensemble> part_;
  std::optional<brdf::qc::Assessment> last_;
  std::vector<Step> steps_;

  // Noise stream 1; `exact` (a material's own values): no outlier check and no noise drawn.
  brdf::ReconstructionOptions reference_options(bool exact) const;
  brdf::qc::Ensemble reference_ensemble(std::span<const brdf::Sample> samples, bool exact) const;
  brdf::qc::Ensemble reference_ensemble(const brdf::Reconstruction& r, bool exact) const;
  // The whole reference scan's reconstruction at the part's directions (no sigma): for the difference
  // scale of a part measured along other directions.
  std::vector<brdf::Sample> reference_values_at(std::span<const brdf::Sample> part) const;
  std::vector<brdf::Sample> material_at(std::span<const brdf::Sample> part) const;  // its f_r, the part's sigmas
  // The reference scan's samples nearest each part sample, in the part's order (so their model-misfit
  // draws pair); nullopt when one has none within kSameDirectionRad.
  std::optional<std::vector<brdf::Sample>> reference_at(std::span<const brdf::Sample> part) const;
  const brdf::qc::Ensemble& compared() const { return same_directions_ ? *same_directions_ : reference_; }
  // Reference directions in the last comparison, that of n part samples: n when paired, else a scan's
  // all (a material, unpaired: 0).
  int compared_samples(int n) const {
    return same_directions_ ? n : ref_.kind == QcReference::Kind::scan ? static_cast<int>(ref_.samples.size()) : 0;
  }
};

}  // namespace gantry::daemon
