// The bordered replay objective the optimiser's inner loop uses against the direct form it replaces.
#include <catch2/catch.hpp>

#include "base/rng.h"
#include "brdf/replay_objective.h"
#include "small_model.h"

namespace {

std::vector<std::int32_t> distinct_rows(const brdf::Model& m, std::size_t count, brdf::Rng& rng) {
  std::vector<std::int32_t> rows;
  while (rows.size() < count) {
    const auto r = static_cast<std::int32_t>(rng.below(m.cell_count()));
    if (std::find(rows.begin(), rows.end(), r) == rows.end()) rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST_CASE("The bordered replay objective equals the direct one for every base size and setting", "[directions][replay]") {
  const auto& m = test::small().model;
  brdf::Rng rng(7);
  int compared = 0;
  for (std::size_t base = 0; base <= 14; ++base)
    for (const brdf::RidgeSettings s : {brdf::RidgeSettings{static_cast<int>(base) + 1, 40.0}, brdf::RidgeSettings{3, 0.5},
                                        brdf::RidgeSettings{1000, 40.0}, brdf::RidgeSettings{static_cast<int>(base) + 1, 1e-3}}) {
      const auto rows = distinct_rows(m, base + 4, rng);
      const std::vector<std::int32_t> fixed(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(base));
      const brdf::ReplayBorder border(m, fixed, s);
      for (std::size_t c = base; c < rows.size(); ++c) {
        std::vector<std::int32_t> all = fixed;
        all.push_back(rows[c]);
        const double direct = brdf::replay_objective(m, all, s), bordered = border.with(rows[c]);
        CAPTURE(base, s.components, s.eta, direct, bordered);
        // E is a difference of traces near sum sigma^2, so a small eta (G near singular) loses digits in
        // both forms alike.
        CHECK(bordered == Approx(direct).epsilon(s.eta >= 0.5 ? 1e-9 : 1e-7));
        ++compared;
      }
    }
  CHECK(compared == 15 * 4 * 4);
}

TEST_CASE("The bordered replay objective ranks candidates as the direct one does", "[directions][replay]") {
  const auto& m = test::small().model;
  brdf::Rng rng(11);
  const auto base = distinct_rows(m, 9, rng);
  const brdf::RidgeSettings s{10, 40.0};
  const brdf::ReplayBorder border(m, base, s);
  std::int32_t best_direct = -1, best_bordered = -1;
  double direct_min = 1e300, bordered_min = 1e300;
  for (int c = 0; c < 300; ++c) {
    const auto r = static_cast<std::int32_t>(rng.below(m.cell_count()));
    if (std::find(base.begin(), base.end(), r) != base.end()) continue;
    std::vector<std::int32_t> all = base;
    all.push_back(r);
    if (const double d = brdf::replay_objective(m, all, s); d < direct_min) direct_min = d, best_direct = r;
    if (const double b = border.with(r); b < bordered_min) bordered_min = b, best_bordered = r;
  }
  CHECK(best_direct == best_bordered);
}
