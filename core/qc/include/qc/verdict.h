#pragma once
// A QC verdict with its evidence: the part against the golden reference, criterion by criterion, with
// the guard-banded decision rule of ISO 14253-1 / JCGM 106 (conformity proven, non-conformity proven,
// or neither), applied to the set of values the uncertainty allows:
//   Colour at each aspecular angle: the part's difference from the reference, d = Lab_part - Lab_ref,
//   has per coordinate the central `coverage` interval of its ensemble values (qc/prediction.h; the
//   part's member i against the reference's member i, drawn with the same seed), widened to
//   hold the estimate; the box of those intervals is the uncertainty region. Its CIEDE2000 range at the
//   reference is [lo, hi]: lo at the box's point nearest no difference (0 where an interval holds 0),
//   hi the largest at its corners.
//   Gloss at each geometry: the interval of G_part - G_ref the same way; lo and hi its least and
//   largest magnitude.
//   A criterion passes when hi <= tolerance, fails when lo > tolerance, is undecided otherwise; the
//   verdict fails if any criterion fails, passes if every checked criterion passes, else is undecided.
// No value within the region could change a decided verdict: that is the early-stop rule.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "qc/prediction.h"

namespace brdf::qc {

struct Tolerances {
  std::array<std::optional<double>, 6> delta_e00;  // at kAspecularDeg; nullopt: reported, not checked
  std::array<std::optional<double>, 3> gloss_gu;   // |part - reference| at kGlossGeometries
  double coverage = 0.95;                          // (0.5, 1)
};

// The defaults (docs/qc.md): CIEDE2000 <= 2 at every angle, gloss within 5 GU at 20, 60 and 85 deg.
Tolerances default_tolerances();

enum class Verdict { pass, fail, undecided };
const char* to_string(Verdict v);

struct Criterion {
  std::string name;      // "dE00@-15", ..., "gloss@60"
  double value = 0;      // the estimate: CIEDE2000 or |gloss difference| of the two reconstructions
  double low = 0, high = 0;  // its range over the uncertainty region
  std::optional<double> tolerance;
  Verdict state = Verdict::undecided;
  // tolerance - value (positive: inside), when checked.
  std::optional<double> margin() const { return tolerance ? std::optional<double>(*tolerance - value) : std::nullopt; }
};

struct Assessment {
  Verdict verdict = Verdict::undecided;
  std::vector<Criterion> criteria;  // 6 colour then 3 gloss
};

// Members are paired by index; a reference ensemble of another size must be exact (all members equal).
Assessment assess(const Ensemble& part, const Ensemble& reference, const Tolerances& t);

}  // namespace brdf::qc
