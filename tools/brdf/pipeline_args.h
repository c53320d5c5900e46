#pragma once
// `--reconstruction paper|best` with the `--components` / `--eta` overrides, shared by the commands.
#include <string>

#include "brdf/error.h"
#include "brdf/reconstruction.h"

namespace brdf::cli {

inline ReconstructionOptions reconstruction_options(const std::string& name, int components, double eta) {
  if (name != "paper" && name != "best")
    throw InputError("--reconstruction \"" + name + "\": expected paper or best");
  ReconstructionOptions o;
  o.pipeline = name == "paper" ? Pipeline::paper : Pipeline::best;
  if (components > 0) o.components = components;
  if (eta > 0) o.eta = eta;
  return o;
}

}  // namespace brdf::cli
