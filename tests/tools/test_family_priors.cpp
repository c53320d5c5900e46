// fit-priors' clustering of fitted parameter vectors into families (tools/fit_priors/family_priors.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "base/rng.h"
#include "brdf/analytic/priors.h"
#include "family_priors.h"

namespace {
using brdf::analytic::TwoLobeParams;
constexpr int kP = brdf::analytic::kTwoLobeParams;

// `per` vectors around each of `groups` centres, far apart in every parameter (spread 0.1).
std::vector<TwoLobeParams> grouped(int groups, int per, std::uint64_t seed) {
  brdf::Rng rng(seed);
  std::vector<TwoLobeParams> z;
  for (int g = 0; g < groups; ++g)
    for (int i = 0; i < per; ++i) {
      TwoLobeParams p{};
      for (int k = 0; k < kP; ++k) p[static_cast<std::size_t>(k)] = 3.0 * ((g * 7 + k) % groups) + 0.1 * brdf::standard_normal(rng);
      z.push_back(p);
    }
  return z;
}

}  // namespace

TEST_CASE("k-means restarts keep the partition of least inertia, deterministically", "[fit_priors]") {
  const auto z = grouped(5, 12, 3);
  double one = 0, many = 0, again = 0;
  int kept_one = -1, kept_many = -1, kept_again = -1;
  const auto f1 = fit_priors::cluster_families(z, 5, 1, 0.2, 1, one, kept_one);
  const auto fm = fit_priors::cluster_families(z, 5, 1, 0.2, 40, many, kept_many);
  const auto fa = fit_priors::cluster_families(z, 5, 1, 0.2, 40, again, kept_again);
  CHECK(kept_one == 0);
  CHECK(std::isfinite(many));
  CHECK(many <= one);  // restart 0 is the single seeding, so more restarts never end worse
  CHECK(kept_many >= 0);
  CHECK(kept_many < 40);
  // Five separated groups: the best of 40 seedings recovers them exactly, one family of 12 each.
  REQUIRE(fm.size() == 5);
  for (const auto& f : fm) CHECK(f.members.size() == 12);
  for (const auto& f : fm) {
    const int g = f.members.front() / 12;
    CHECK(std::all_of(f.members.begin(), f.members.end(), [&](int m) { return m / 12 == g; }));
  }
  CHECK(again == many);
  CHECK(kept_again == kept_many);
  REQUIRE(fa.size() == fm.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    CHECK(fa[i].members == fm[i].members);
    CHECK(fa[i].mean == fm[i].mean);
  }
}

TEST_CASE("On structureless data more k-means seedings find a partition of strictly lower inertia", "[fit_priors]") {
  // 100 standard-normal vectors, 8 families: k-means has many local optima there, as on the MERL fits
  // (docs/model.md), so the restarts must be what lowers the inertia.
  brdf::Rng rng(11);
  std::vector<TwoLobeParams> z(100);
  for (auto& p : z)
    for (double& x : p) x = brdf::standard_normal(rng);
  double one = 0, many = 0;
  int kept_one = -1, kept_many = -1;
  fit_priors::cluster_families(z, 8, 1, 0.2, 1, one, kept_one);
  fit_priors::cluster_families(z, 8, 1, 0.2, 50, many, kept_many);
  CHECK(many < one * 0.999);
  CHECK(kept_many > 0);
}

TEST_CASE("Family priors: means of their members, weights over kept members, proper covariances", "[fit_priors]") {
  const auto z = grouped(3, 10, 5);
  double inertia = 0;
  int kept = 0;
  const auto fam = fit_priors::cluster_families(z, 3, 1, 0.2, 20, inertia, kept);
  REQUIRE(fam.size() == 3);
  for (const auto& f : fam) {
    for (int k = 0; k < kP; ++k) {
      double mean = 0;
      for (int m : f.members) mean += z[static_cast<std::size_t>(m)][static_cast<std::size_t>(k)] / static_cast<double>(f.members.size());
      CHECK(f.mean[static_cast<std::size_t>(k)] == Approx(mean).margin(1e-12));
      CHECK(f.chol[brdf::analytic::chol_index(k, k)] > 0);  // a Cholesky factor: positive diagonal
    }
  }
  const std::string src = fit_priors::priors_source(fam, "// test\n");
  CHECK(src.find("kFamilies[]") != std::string::npos);
  CHECK(src.find(", 10, 0.33333333333333331,") != std::string::npos);  // 10 of 30 kept materials
  // L's lower triangle only, one row per line: row r holds r + 1 numbers.
  const auto at = src.find("},\n     {");
  REQUIRE(at != std::string::npos);
  const std::string block = src.substr(at + 9, src.find("}}", at) - at - 9);
  int rows = 0;
  std::size_t start = 0;
  for (std::size_t nl = block.find('\n'); start <= block.size(); nl = block.find('\n', start)) {
    const std::string row = block.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
    const auto numbers = std::count(row.begin(), row.end(), ',') + (nl == std::string::npos ? 1 : 0);
    CHECK(numbers == rows + 1);
    ++rows;
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  CHECK(rows == kP);
}

TEST_CASE("A mixture over k-means partitions: every partition's families, weights summing to one", "[fit_priors]") {
  brdf::Rng rng(11);
  std::vector<TwoLobeParams> z(60);
  for (auto& p : z)
    for (double& x : p) x = brdf::standard_normal(rng);
  std::vector<double> inertia;
  const auto one = fit_priors::partition_mixture(z, 4, 7, 0.2, 1, 1, inertia);
  REQUIRE(inertia.size() == 1);
  double single = 0;
  int kept = 0;
  const auto direct = fit_priors::cluster_families(z, 4, 7, 0.2, 1, single, kept);
  CHECK(inertia[0] == single);
  REQUIRE(one.size() == direct.size());
  for (std::size_t i = 0; i < one.size(); ++i) CHECK(one[i].name == direct[i].name);  // P = 1: names unchanged

  const auto mix = fit_priors::partition_mixture(z, 4, 7, 0.2, 1, 3, inertia);
  REQUIRE(inertia.size() == 3);
  CHECK(inertia[0] == single);  // partition p is seeded with seed + p
  std::size_t members = 0;
  for (const auto& f : mix) members += f.members.size();
  CHECK(members == 3 * 60);  // each partition assigns every material (no family of one here)
  std::vector<std::string> names;
  for (const auto& f : mix) names.push_back(f.name);
  std::sort(names.begin(), names.end());
  CHECK(std::adjacent_find(names.begin(), names.end()) == names.end());
  CHECK(mix.front().name.rfind("p1-", 0) == 0);
  CHECK(mix.back().name.rfind("p3-", 0) == 0);
  // The table's weights are members over all kept members: each partition carries a third.
  const std::string src = fit_priors::priors_source(mix, "// test\n");
  double sum = 0;
  for (std::size_t at = src.find("{\"p"); at != std::string::npos; at = src.find("{\"p", at + 1)) {
    const std::size_t c1 = src.find(", ", at), c2 = src.find(", ", c1 + 2);
    sum += std::stod(src.substr(c2 + 2));
  }
  CHECK(sum == Approx(1.0).margin(1e-12));
}
