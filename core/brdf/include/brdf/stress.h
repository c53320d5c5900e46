#pragma once
// A numerical stress test of the reconstruction on a model alone: training observation j is replayed
// (x = mu + Q u_j, unmapped to f_r at the sample cells), reconstructed under adverse conditions, and its
// full-volume mapped error computed exactly from the coefficients. Each case reports its error, or the
// error message it is expected to raise; none may produce NaN.
#include <cstdint>
#include <string>
#include <vector>

#include "brdf/model_file.h"
#include "brdf/reconstruction.h"

namespace brdf {

struct StressCase {
  std::string name;
  std::string expect;      // "finite" or "error"
  double mapped_rmse = 0;  // mean over the replayed observations (finite cases)
  bool ok = false;         // finite result / the expected error raised
  std::string detail;      // the error message, or a note
};

// n samples per reconstruction, `observations` training observations replayed, seed for the cells
// and the noise.
std::vector<StressCase> run_stress(const Model& model, int n, int observations, std::uint64_t seed,
                                   const ReconstructionOptions& o);

}  // namespace brdf
