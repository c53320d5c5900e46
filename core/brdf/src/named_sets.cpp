#include "brdf/named_sets.h"

#include <algorithm>
#include <cstdlib>

namespace brdf {

const std::vector<NamedSetInfo>& named_sets() {
  static const std::vector<NamedSetInfo> sets = {
      {NamedSet::optimized, "optimized", {}, true},
      {NamedSet::table1, "table1", {1, 2, 5, 10, 20}, true},
      {NamedSet::table2, "table2", {1, 2, 5}, false},
      {NamedSet::industry, "industry", {5}, true},
      {NamedSet::random, "random", {}, true},
  };
  return sets;
}

const NamedSetInfo* named_set(const std::string& name) {
  for (const auto& s : named_sets())
    if (name == s.name) return &s;
  return nullptr;
}

const char* set_name(NamedSet s) {
  for (const auto& i : named_sets())
    if (i.set == s) return i.name;
  std::abort();  // every enumerator is in the table
}

bool set_has(const NamedSetInfo& s, int n) {
  return s.counts.empty() || std::find(s.counts.begin(), s.counts.end(), n) != s.counts.end();
}

std::string counts_text(const NamedSetInfo& s) {
  std::string t;
  for (std::size_t i = 0; i < s.counts.size(); ++i)
    t += (i == 0 ? "n = " : i + 1 == s.counts.size() ? " or " : ", ") + std::to_string(s.counts[i]);
  return t;
}

std::string point_set_names() {
  std::vector<const char*> names;
  for (const auto& s : named_sets())
    if (s.point) names.push_back(s.name);
  std::string t;
  for (std::size_t i = 0; i < names.size(); ++i) t += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
  return t;
}

}  // namespace brdf
