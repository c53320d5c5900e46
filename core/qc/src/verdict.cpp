#include "qc/verdict.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "brdf/instrument_geometry.h"

namespace brdf::qc {

namespace {

// The q-quantile of v by linear interpolation between order statistics (Hyndman and Fan 1996, type 7).
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// The central `coverage` interval of values, widened to hold `estimate`.
std::pair<double, double> interval(const std::vector<double>& values, double estimate, double coverage) {
  return {std::min(estimate, quantile(values, (1 - coverage) / 2)), std::max(estimate, quantile(values, (1 + coverage) / 2))};
}

Criterion decide(std::string name, double value, double low, double high, std::optional<double> tol) {
  Criterion c;
  c.name = std::move(name);
  c.value = value;
  c.low = std::min(low, value);
  c.high = std::max(high, value);
  c.tolerance = tol;
  if (tol) c.state = c.high <= *tol ? Verdict::pass : c.low > *tol ? Verdict::fail : Verdict::undecided;
  return c;
}

std::string angle_name(const char* what, double deg) {
  std::string s(what);
  s += '@';
  s += std::to_string(static_cast<int>(deg));
  return s;
}

}  // namespace

Tolerances default_tolerances() {
  Tolerances t;
  t.delta_e00.fill(2.0);
  t.gloss_gu.fill(5.0);
  return t;
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::pass: return "pass";
    case Verdict::fail: return "fail";
    case Verdict::undecided: return "undecided";
  }
  return "undecided";
}

Assessment assess(const Ensemble& part, const Ensemble& reference, const Tolerances& t) {
  const std::size_t n = part.members.size();
  if (n == 0) throw std::logic_error("qc::assess: an empty ensemble");
  const bool paired = reference.members.size() == n;
  if (!paired && !reference.members.empty() && reference.members.size() != 1)
    throw std::logic_error("qc::assess: ensembles of different sizes");
  auto ref_member = [&](std::size_t i) -> const Figures& { return paired ? reference.members[i] : reference.estimate; };
  Assessment a;
  for (std::size_t k = 0; k < kAspecularDeg.size(); ++k) {
    const Lab& r = reference.estimate.lab[k];
    const Lab& est = part.estimate.lab[k];
    const double d_est[3] = {est.L - r.L, est.a - r.a, est.b - r.b};
    std::pair<double, double> box[3];
    for (int c = 0; c < 3; ++c) {
      std::vector<double> d(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Lab& p = part.members[i].lab[k];
        const Lab& q = ref_member(i).lab[k];
        d[i] = c == 0 ? p.L - q.L : c == 1 ? p.a - q.a : p.b - q.b;
      }
      box[c] = interval(d, d_est[c], t.coverage);
    }
    auto at = [&](double dl, double da, double db) { return ciede2000(r, {r.L + dl, r.a + da, r.b + db}); };
    const double low = at(std::clamp(0.0, box[0].first, box[0].second), std::clamp(0.0, box[1].first, box[1].second),
                          std::clamp(0.0, box[2].first, box[2].second));
    double high = 0;
    for (int corner = 0; corner < 8; ++corner)
      high = std::max(high, at(corner & 1 ? box[0].second : box[0].first, corner & 2 ? box[1].second : box[1].first,
                               corner & 4 ? box[2].second : box[2].first));
    a.criteria.push_back(decide(angle_name("dE00", kAspecularDeg[k]), ciede2000(r, est), low, high, t.delta_e00[k]));
  }
  for (std::size_t g = 0; g < kGlossGeometries.size(); ++g) {
    std::vector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = part.members[i].gloss_gu[g] - ref_member(i).gloss_gu[g];
    const double d_est = part.estimate.gloss_gu[g] - reference.estimate.gloss_gu[g];
    const auto [lo, hi] = interval(d, d_est, t.coverage);
    const double low = lo <= 0 && hi >= 0 ? 0.0 : std::min(std::abs(lo), std::abs(hi));
    a.criteria.push_back(decide(angle_name("gloss", kGlossGeometries[g].angle_deg), std::abs(d_est), low,
                                std::max(std::abs(lo), std::abs(hi)), t.gloss_gu[g]));
  }
  bool all_pass = true, checked = false;
  for (const Criterion& c : a.criteria) {
    if (!c.tolerance) continue;
    checked = true;
    if (c.state == Verdict::fail) {
      a.verdict = Verdict::fail;
      return a;
    }
    all_pass &= c.state == Verdict::pass;
  }
  a.verdict = checked && all_pass ? Verdict::pass : Verdict::undecided;
  return a;
}

}  // namespace brdf::qc
