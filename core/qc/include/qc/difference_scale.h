#pragma once
// How far a part's shape is from its reference's, as a share of how far the model's training materials
// are from their mean: the scale of what the model misses in their difference (qc/prediction.h).
//
// The reconstruction is linear in the mapped values (eq. 1 of Nielsen et al. 2015, fixed weights), so
// the error of the difference of two reconstructions along the same directions is the reconstruction
// error of the difference signal delta = x_part - x_ref. For the same material delta is noise and the
// two misfits cancel; otherwise delta is treated as a material of its own, with the posterior's model
// and prior spread scaled by lambda:
//   d_ic = y_part,ic - y_ref,ic - mean_i(...)         (channel c's offset removed: a tint is nearly a
//                                                      constant in the mapped domain, which the model's
//                                                      mean and first components carry),
//   lambda^2 = max(0, mean(d^2) - (n - 1) / n mean(v_part + v_ref)) / T,
// v the samples' mapped noise variances (delta method, 0 without a sigma) and T the same mean square
// of the training observations' deviations from the model's mean at those directions, offsets removed.
#include <span>

#include "brdf/model_file.h"
#include "brdf/reconstruction.h"

namespace brdf::qc {

// lambda >= 0 for a part and a reference given at the same directions, paired by index (the
// reference's sigmas may be absent: values known without noise). InputError when a direction has no
// model cell near it; 0 with fewer than two samples.
double difference_scale(const Model& model, std::span<const Sample> part, std::span<const Sample> reference);

}  // namespace brdf::qc
