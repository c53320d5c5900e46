#pragma once
// Families of fitted parameter vectors (k-means on standardised parameters, k-means++ seeding, the
// least-inertia run of `restarts` seeds derived from `seed`) and their Gaussian priors (mean; covariance shrunk towards its diagonal, Ledoit-Wolf style with
// a fixed weight, so that a family smaller than the dimension still has a proper covariance), written
// as the C++ table core/brdf/generated/fitted_priors.cpp.
#include <cstdint>
#include <string>
#include <vector>

#include "brdf/analytic/two_lobe.h"

namespace fit_priors {

struct Family {
  std::string name;
  std::vector<int> members;  // indices into the fitted list
  brdf::analytic::TwoLobeParams mean{};
  std::vector<double> chol;  // the lower triangle, packed by rows (brdf::analytic::chol_index)
};

// inertia_out: the kept run's sum of squared (standardised) distances to its centres; kept_restart: its index.
std::vector<Family> cluster_families(const std::vector<brdf::analytic::TwoLobeParams>& z, int k, std::uint64_t seed,
                                     double shrink, int restarts, double& inertia_out, int& kept_restart);

// The families of `partitions` clusterings (seeds seed, seed + 1, ...; each as cluster_families), named
// "pN-..." when there is more than one: a mixture over partitions, since k-means has many optima of
// similar inertia and one partition alone moves the database (docs/model.md). inertia_out: per partition.
std::vector<Family> partition_mixture(const std::vector<brdf::analytic::TwoLobeParams>& z, int k, std::uint64_t seed,
                                      double shrink, int restarts, int partitions, std::vector<double>& inertia_out);

// Weights are over the materials in kept families (a family of one is dropped: no covariance).
std::string priors_source(const std::vector<Family>& families, const std::string& provenance);

}  // namespace fit_priors
