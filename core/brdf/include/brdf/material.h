#pragma once
// A source of isotropic reflectance: a measured table, a neural fit or an analytic model.
// Values are f_r in 1/sr for red, green and blue.
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "brdf/rusinkiewicz.h"

namespace brdf {

using Rgb = std::array<double, 3>;

class Material {
 public:
  virtual ~Material() = default;

  virtual const std::string& name() const = 0;

  // f_r at a direction whose light and view are above the horizon. Below the horizon the value is
  // meaningless (callers mask it out).
  virtual Rgb eval(const HalfDiff& hd) const = 0;

  // f_r at the bin start of each MERL cell in `cells`, channel-major: out[c * cells.size() + n].
  // A cell the source did not measure is written as a negative value. The default evaluates eval()
  // per cell; sources override it with something faster.
  virtual void decode(std::span<const std::uint32_t> cells, float* out) const;

  // Drops any cached table (sources read from large files); the next call reloads it.
  virtual void release() const {}
  // Loads what eval() needs, so that eval() cannot fail later (inside a parallel loop, where an error
  // could not be reported): call before evaluating from several threads. Throws InputError.
  virtual void prepare() const {}
};

}  // namespace brdf
