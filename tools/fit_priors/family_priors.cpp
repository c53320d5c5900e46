#include "family_priors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "base/rng.h"
#include "brdf/analytic/priors.h"

namespace fit_priors {
namespace a = brdf::analytic;
namespace {
constexpr int kFamilyParams = a::kTwoLobeParams;
namespace zi = a::two_lobe_z;

// A short name from what the family's mean looks like: its sharp lobe's roughness and the balance of
// the lobes' colour at normal incidence against the diffuse albedo (green channel).
std::string describe(const a::TwoLobeParams& mean) {
  const a::TwoLobe t = a::two_lobe_from_params(mean);
  const double spec = std::exp(mean[zi::lobe_colour(0, 1)]) + std::exp(mean[zi::lobe_colour(1, 1)]);
  const double diffuse = t.diffuse[1];
  const char* balance = spec > 10 * diffuse ? "specular" : spec > diffuse ? "glossy" : "diffuse";
  const char* finish = t.lobe[0].alpha < 0.02 ? "sharp" : t.lobe[0].alpha < 0.08 ? "smooth" : "rough";
  return std::string(finish) + "-" + balance;
}

// One k-means run on the rows of S: labels into `label`, returns the inertia.
double lloyd(const Eigen::MatrixXd& S, int k, std::uint64_t seed, std::vector<int>& label) {
  const int n = static_cast<int>(S.rows());
  brdf::Rng rng(seed);
  Eigen::MatrixXd C(k, S.cols());
  C.row(0) = S.row(static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n))));
  for (int c = 1; c < k; ++c) {
    Eigen::VectorXd d2(n);
    for (int i = 0; i < n; ++i) d2[i] = (C.topRows(c).rowwise() - S.row(i)).rowwise().squaredNorm().minCoeff();
    double u = rng.uniform() * d2.sum();
    int pick = n - 1;
    for (int i = 0; i < n; ++i)
      if ((u -= d2[i]) <= 0) {
        pick = i;
        break;
      }
    C.row(c) = S.row(pick);
  }
  label.assign(static_cast<std::size_t>(n), -1);
  for (int iter = 0; iter < 100; ++iter) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      Eigen::Index best;
      (C.rowwise() - S.row(i)).rowwise().squaredNorm().minCoeff(&best);
      if (label[static_cast<std::size_t>(i)] != static_cast<int>(best)) changed = true;
      label[static_cast<std::size_t>(i)] = static_cast<int>(best);
    }
    for (int c = 0; c < k; ++c) {
      Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(S.cols());
      int count = 0;
      for (int i = 0; i < n; ++i)
        if (label[static_cast<std::size_t>(i)] == c) sum += S.row(i), ++count;
      if (count > 0) C.row(c) = sum / count;
    }
    if (!changed) break;
  }
  double inertia = 0;
  for (int i = 0; i < n; ++i) inertia += (C.row(label[static_cast<std::size_t>(i)]) - S.row(i)).squaredNorm();
  return inertia;
}

}  // namespace

std::vector<Family> cluster_families(const std::vector<a::TwoLobeParams>& z, int k, std::uint64_t seed, double shrink,
                                     int restarts, double& inertia_out, int& kept_restart) {
  const int n = static_cast<int>(z.size());
  Eigen::MatrixXd X(n, kFamilyParams);
  for (int i = 0; i < n; ++i)
    for (int p = 0; p < kFamilyParams; ++p) X(i, p) = z[static_cast<std::size_t>(i)][static_cast<std::size_t>(p)];
  const Eigen::RowVectorXd mu = X.colwise().mean();
  Eigen::RowVectorXd sd = ((X.rowwise() - mu).array().square().colwise().sum() / std::max(n - 1, 1)).sqrt();
  for (int p = 0; p < kFamilyParams; ++p) sd[p] = std::max(sd[p], 1e-6);
  const Eigen::MatrixXd S = (X.rowwise() - mu).array().rowwise() / sd.array();

  // k-means++ seeding (Arthur and Vassilvitskii 2007), then Lloyd iterations, from `restarts` seeds;
  // the labelling of least inertia (sum of squared distances to the centres) is kept, ties to the
  // lower restart (restart 0 is seeded with `seed` itself).
  if (restarts < 1 || k < 1 || n < k) throw std::logic_error("cluster_families: needs restarts >= 1 and 1 <= k <= materials");
  std::vector<int> label;
  double best_inertia = std::numeric_limits<double>::infinity();
  for (int r = 0; r < restarts; ++r) {
    std::vector<int> l;
    const std::uint64_t run_seed = r == 0 ? seed : seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(r);
    const double inertia = lloyd(S, k, run_seed, l);
    if (inertia < best_inertia) best_inertia = inertia, label = std::move(l), kept_restart = r;
  }
  inertia_out = best_inertia;

  std::vector<Family> out;
  for (int c = 0; c < k; ++c) {
    Family f;
    for (int i = 0; i < n; ++i)
      if (label[static_cast<std::size_t>(i)] == c) f.members.push_back(i);
    if (f.members.size() < 2) continue;
    const int m = static_cast<int>(f.members.size());
    Eigen::MatrixXd Y(m, kFamilyParams);
    for (int i = 0; i < m; ++i) Y.row(i) = X.row(f.members[static_cast<std::size_t>(i)]);
    const Eigen::RowVectorXd fm = Y.colwise().mean();
    const Eigen::MatrixXd D = Y.rowwise() - fm;
    Eigen::MatrixXd cov = D.transpose() * D / (m - 1);
    const Eigen::VectorXd diag = cov.diagonal();
    cov = (1 - shrink) * cov;
    cov.diagonal() += shrink * diag + Eigen::VectorXd::Constant(kFamilyParams, 1e-6);
    const Eigen::MatrixXd L = cov.llt().matrixL();
    for (int p = 0; p < kFamilyParams; ++p) f.mean[static_cast<std::size_t>(p)] = fm[p];
    f.chol.assign(static_cast<std::size_t>(brdf::analytic::kCholEntries), 0.0);
    for (int r = 0; r < kFamilyParams; ++r)
      for (int q = 0; q <= r; ++q) f.chol[brdf::analytic::chol_index(r, q)] = L(r, q);
    f.name = describe(f.mean);
    out.push_back(std::move(f));
  }
  // A deterministic order: by the sharp lobe's roughness, then size.
  std::sort(out.begin(), out.end(), [](const Family& x, const Family& y) {
    const int alpha0 = zi::lobe_alpha(0);
    return x.mean[alpha0] != y.mean[alpha0] ? x.mean[alpha0] < y.mean[alpha0] : x.members.size() > y.members.size();
  });
  for (std::size_t i = 0; i < out.size(); ++i) {
    int same = 0;
    for (std::size_t j = 0; j < i; ++j) same += out[j].name.rfind(out[i].name, 0) == 0;
    if (same > 0) out[i].name.append(1, '-').append(std::to_string(same + 1));
  }
  return out;
}

std::vector<Family> partition_mixture(const std::vector<a::TwoLobeParams>& z, int k, std::uint64_t seed, double shrink,
                                      int restarts, int partitions, std::vector<double>& inertia_out) {
  if (partitions < 1) throw std::logic_error("partition_mixture: needs partitions >= 1");
  inertia_out.clear();
  if (partitions == 1) {
    double inertia = 0;
    int kept = 0;
    auto out = cluster_families(z, k, seed, shrink, restarts, inertia, kept);
    inertia_out.push_back(inertia);
    return out;
  }
  std::vector<Family> out;
  for (int p = 0; p < partitions; ++p) {
    double inertia = 0;
    int kept = 0;
    for (Family& f : cluster_families(z, k, seed + static_cast<std::uint64_t>(p), shrink, restarts, inertia, kept)) {
      std::string name(1, 'p');
      name.append(std::to_string(p + 1)).append(1, '-').append(f.name);
      f.name = std::move(name);
      out.push_back(std::move(f));
    }
    inertia_out.push_back(inertia);
  }
  return out;
}

std::string priors_source(const std::vector<Family>& families, const std::string& provenance) {
  std::size_t kept = 0;
  for (const Family& f : families) kept += f.members.size();
  std::string s;
  char b[160];
  s += "// Generated by tools/fit_priors; do not edit. Regenerate with the command in docs/model.md.\n";
  s += provenance;
  s += "#include \"brdf/analytic/priors.h\"\n\nnamespace brdf::analytic {\nnamespace {\n\n";
  s += "constexpr FamilyPrior kFamilies[] = {\n";
  for (const Family& f : families) {
    std::snprintf(b, sizeof b, "    {\"%s\", %zu, %.17g,\n     {", f.name.c_str(), f.members.size(),
                  static_cast<double>(f.members.size()) / static_cast<double>(kept));
    s += b;
    for (int p = 0; p < kFamilyParams; ++p) {
      std::snprintf(b, sizeof b, "%s%.9g", p ? ", " : "", f.mean[static_cast<std::size_t>(p)]);
      s += b;
    }
    s += "},\n     {";
    for (int r = 0; r < kFamilyParams; ++r)
      for (int q = 0; q <= r; ++q) {
        const char* sep = !r ? "" : !q ? ",\n      " : ", ";  // one row of L per line
        std::snprintf(b, sizeof b, "%s%.9g", q && !r ? ", " : sep, f.chol[brdf::analytic::chol_index(r, q)]);
        s += b;
      }
    s += "}},\n";
  }
  s += "};\n\n}  // namespace\n\nstd::span<const FamilyPrior> fitted_priors() { return kFamilies; }\n\n}  // namespace brdf::analytic\n";
  return s;
}

}  // namespace fit_priors
