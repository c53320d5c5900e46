#pragma once
// `--reconstruction paper|best|ridge` with the `--components` / `--eta` overrides, shared by the commands
// (ridge: best's held-out k and eta with eq. 12 instead of the kernel prior).
#include <string>

#include "base/error.h"
#include "brdf/reconstruction.h"

namespace brdf::cli {

inline ReconstructionOptions reconstruction_options(const std::string& name, int components, double eta) {
  if (name != "paper" && name != "best" && name != "ridge")
    throw InputError("--reconstruction \"" + name + "\": expected paper, best or ridge");
  ReconstructionOptions o;
  o.pipeline = name == "paper" ? Pipeline::paper : Pipeline::best;
  if (name == "ridge") o.kernel_width = 0;
  if (components > 0) o.components = components;
  if (eta > 0) o.eta = eta;
  return o;
}

}  // namespace brdf::cli
