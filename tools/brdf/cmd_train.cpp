#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <set>

#include <spdlog/spdlog.h>

#include "base/checksum.h"
#include "base/error.h"
#include "base/output_file.h"
#include "brdf/analytic/generator.h"
#include "brdf/material_source.h"
#include "brdf/model_file.h"
#include "brdf/training.h"
#include "commands.h"
#include "brdf/holdout_sets.h"
#include "model_paths.h"

namespace brdf::cli {
namespace {

struct TrainArgs {
  std::vector<std::string> materials;
  int builtin = 0;
  std::uint64_t seed = 1;
  std::string exclude, holdout, out, split;
  int components = 0;
  double eps = 1e-3, cos_clip = 0.01, split_threshold = 10.0;
};

double peak_rss_gib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / (1024.0 * 1024.0);
}

void print_summary(const std::filesystem::path& out, const TrainedModel& tm, std::uint64_t checksum,
                   std::size_t n_holdout) {
  const auto& s = tm.pca.sigma;
  const double total = s.array().square().sum();
  auto cumulative = [&](int k) { return s.head(std::min<Eigen::Index>(k, s.size())).array().square().sum() / total; };
  std::printf("model %s (%s)\n", out.c_str(), tm.role.c_str());
  std::printf("  source        %s\n", tm.source.c_str());
  std::printf("  materials     %zu (%zu observations), held out %zu\n", tm.materials.size(), 3 * tm.materials.size(),
              n_holdout);
  std::printf("  cells         %zu valid of 1458000\n", tm.cells.size());
  std::printf("  components    %ld\n", static_cast<long>(s.size()));
  std::printf("  sigma 1..5   ");
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(5, s.size()); ++i) std::printf(" %.1f", s(i));
  std::printf("\n  explained     %.4f (1), %.4f (5), %.4f (10), %.4f (20)\n", cumulative(1), cumulative(5),
              cumulative(10), cumulative(20));
  if (!tm.holdout.empty()) {
    std::printf("  held-out projection RMSE (mapped, mean over materials x channels):\n");
    for (int k : {0, 1, 5, 10, 20, static_cast<int>(s.size())}) {
      if (k > s.size()) continue;
      double sum = 0;
      for (const auto& h : tm.holdout) sum += h.rmse_by_k[k][0] + h.rmse_by_k[k][1] + h.rmse_by_k[k][2];
      std::printf("    k = %-4d %.4f\n", k, sum / (3.0 * tm.holdout.size()));
    }
  }
  std::printf("  time          %.1f s (decode %.1f s), peak memory %.2f GiB\n", tm.seconds_total, tm.seconds_decode,
              peak_rss_gib());
  std::printf("  checksum      %s\n", hex64(checksum).c_str());
}

// The materials of --materials and --builtin, names unique; `source` says where they came from.
std::vector<std::unique_ptr<Material>> train_materials(const TrainArgs& a, std::string& source) {
  std::vector<std::unique_ptr<Material>> owned;
  if (!a.materials.empty()) {
    std::vector<std::filesystem::path> paths(a.materials.begin(), a.materials.end());
    owned = open_materials(paths);
    source = "files:";
    for (const auto& p : a.materials) source += " " + p;
  }
  if (a.builtin > 0) {
    for (auto& m : analytic::generate_materials(a.builtin, a.seed))
      owned.push_back(std::make_unique<analytic::AnalyticMaterial>(std::move(m)));
    source += (source.empty() ? "" : " plus ") + std::string("builtin analytic database, ") + std::to_string(a.builtin) +
              " materials, seed " + std::to_string(a.seed);
  }
  std::set<std::string> seen;
  for (const auto& m : owned)
    if (!seen.insert(m->name()).second)
      throw InputError("material \"" + m->name() + "\" is given twice (names must be unique in a training set)");
  return owned;
}

// Training and held-out materials after --exclude and --holdout, each name of which must be given.
void split_training(const TrainArgs& a, const std::vector<std::unique_ptr<Material>>& owned,
                    std::vector<const Material*>& training, std::vector<const Material*>& holdout) {
  std::set<std::string> excluded, held;
  for (const auto& n : split_commas(a.exclude)) excluded.insert(n);
  if (!a.holdout.empty())
    for (const auto& n : holdout_names(a.holdout)) held.insert(n);
  std::set<std::string> names;
  for (const auto& m : owned) names.insert(m->name());
  for (const auto& n : excluded)
    if (!names.count(n)) throw InputError("--exclude: material \"" + n + "\" is not among the given materials");
  for (const auto& n : held)
    if (!names.count(n)) throw InputError("--holdout: material \"" + n + "\" is not among the given materials");
  for (const auto& m : owned) {
    if (held.count(m->name()))
      holdout.push_back(m.get());
    else if (!excluded.count(m->name()))
      training.push_back(m.get());
  }
}

// The Sec. 8 soft and specular models beside `out`, trained on the two parts of the training set.
void train_split(const TrainArgs& a, TrainedModel& tm, const std::vector<const Material*>& training,
                 const std::vector<const Material*>& holdout, const TrainOptions& opt, const TrainProgress& progress,
                 OutputSet& set) {
  std::vector<const Material*> soft, specular;
  for (std::size_t t = 0; t < training.size(); ++t)
    (tm.split_rule.is_specular(tm.peak_ratio[t]) ? specular : soft).push_back(training[t]);
  std::printf("soft/specular split at peak ratio %.3g: %zu soft, %zu specular\n", a.split_threshold, soft.size(),
              specular.size());
  for (const auto& [role, part] : {std::pair{"soft", &soft}, std::pair{"specular", &specular}})
    if (part->size() < 2)
      throw InputError(std::string("--split: the ") + role + " set has " + std::to_string(part->size()) +
                       " materials, at least 2 are needed (adjust --split-threshold)");
  tm = TrainedModel{};  // its memory, before the next training
  for (const auto& [role, part] : {std::pair{"soft", &soft}, std::pair{"specular", &specular}}) {
    TrainOptions sub = opt;
    sub.role = role;
    const TrainedModel stm = train_model(*part, holdout, sub, progress);
    const auto path = sibling_model(a.out, role);
    print_summary(path, stm, write_model(set.add(path), stm), holdout.size());
  }
}

int run_train(const TrainArgs& a) {
  if (a.materials.empty() && a.builtin == 0)
    throw InputError("give --materials PATH..., --builtin N, or both (measured materials and N built-in ones)");
  if (a.builtin < 0 || a.builtin > 10000) throw InputError("--builtin " + std::to_string(a.builtin) + " outside [1, 10000]");
  if (!a.split.empty() && a.split != "soft-specular")
    throw InputError("--split \"" + a.split + "\": the only split is \"soft-specular\"");
  std::string source;
  const auto owned = train_materials(a, source);
  std::vector<const Material*> training, holdout;
  split_training(a, owned, training, holdout);
  if (!a.exclude.empty()) source += " excluding " + a.exclude;
  if (!a.holdout.empty()) source += " holding out " + a.holdout;

  TrainOptions opt;
  opt.mapping = {a.eps, a.cos_clip};
  opt.max_components = a.components;
  opt.source = source;
  opt.split_rule.threshold = a.split_threshold;
  const TrainProgress progress = [](const std::string& stage) { spdlog::info("{}", stage); };

  const std::filesystem::path out = a.out;
  check_output_target(out, "model");
  if (a.split == "soft-specular")
    for (const char* role : {"soft", "specular"}) check_output_target(sibling_model(out, role), "model");
  TrainedModel tm = train_model(training, holdout, opt, progress);
  // The models of one command are one set: each is written under a temporary name, and only once all
  // are written are they renamed into place, so a failure leaves the earlier set whole.
  OutputSet set;
  print_summary(out, tm, write_model(set.add(out), tm), holdout.size());
  if (a.split == "soft-specular") train_split(a, tm, training, holdout, opt, progress, set);
  set.commit();
  return 0;
}

}  // namespace

Action add_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  app.add_option("--materials", a->materials, "MERL .binary files, nbrdf-mlp-1 .json files, or folders of them");
  app.add_option("--builtin", a->builtin,
                 "Train on N materials of the built-in analytic database (with --materials: beside them)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", a->seed, "Seed of the built-in database")->capture_default_str();
  app.add_option("--exclude", a->exclude, "Comma-separated material names to leave out");
  app.add_option("--holdout", a->holdout,
                 "Materials kept out of training and reported as projection errors: paper10 or NAME,...");
  app.add_option("--out", a->out, "The model file to write")->required();
  app.add_option("--components", a->components, "Keep at most K components (default: all non-null)")->check(CLI::Range(1, 100000));
  app.add_option("--eps", a->eps, "eps of the log-relative mapping (eq. 1)")->capture_default_str()->check(finite_in(kMinMappingEps, kMaxMappingEps));
  app.add_option("--cos-clip", a->cos_clip, "Lower clip of the cosine weight (eq. 2)")->capture_default_str()->check(finite_in(kMinCosClip, 1));
  app.add_option("--split", a->split,
                 "soft-specular: also train the Sec. 8 soft and specular models (MODEL.soft.ext, MODEL.specular.ext)");
  app.add_option("--split-threshold", a->split_threshold, "Peak ratio above which a material is specular")
      ->capture_default_str()->check(finite_in(kMinSplitThreshold, kMaxSplitThreshold));
  return [a] { return run_train(*a); };
}

}  // namespace brdf::cli
