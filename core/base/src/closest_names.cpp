#include "base/closest_names.h"

#include <algorithm>
#include <cctype>
#include <numeric>

namespace brdf {
namespace {

char lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }

std::string lowered(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), lower);
  return out;
}

// The optimal-string-alignment distance of a and b as given (case counts).
int osa_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  // d[i][j]: distance of a's first i and b's first j characters (Damerau's recurrence with the
  // restriction that no substring is edited twice), three rows kept.
  std::vector<int> before(m + 1), prev(m + 1), cur(m + 1);
  std::iota(prev.begin(), prev.end(), 0);
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = std::min(cur[j], before[j - 2] + 1);
    }
    std::swap(before, prev);
    std::swap(prev, cur);
  }
  return prev[m];
}

}  // namespace

int edit_distance(std::string_view a, std::string_view b) { return osa_distance(lowered(a), lowered(b)); }

std::vector<std::string> closest_names(std::string_view wanted, const std::vector<std::string>& names, std::size_t limit) {
  if (wanted.size() > 256) return {};  // no name is that long; the distance's cost is |a| |b|
  const int bound = std::max<int>(2, static_cast<int>(wanted.size()) / 4);
  const std::string w = lowered(wanted);
  std::vector<std::pair<int, std::size_t>> near;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string n = lowered(names[i]);
    const int d = !w.empty() && n != w && n.find(w) != std::string::npos ? 1 : osa_distance(w, n);
    if (d <= bound) near.emplace_back(d, i);
  }
  std::stable_sort(near.begin(), near.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (std::size_t k = 0; k < near.size() && k < limit; ++k) out.push_back(names[near[k].second]);
  return out;
}

std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& names) {
  const auto near = closest_names(wanted, names);
  if (near.empty()) return {};
  std::string s = " (did you mean ";
  for (std::size_t i = 0; i < near.size(); ++i) {
    if (i) s += i + 1 == near.size() ? " or " : ", ";
    s += near[i];
  }
  return s + "?)";
}

}  // namespace brdf
