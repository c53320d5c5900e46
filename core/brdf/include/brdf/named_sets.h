#pragma once
// The named direction sets a request or `--directions` may give, with the sample counts each exists
// for: the one table of their names (docs/estimation.md). A set not named here is a DIRS.json file.
#include <optional>
#include <string>
#include <vector>

namespace brdf {

enum class NamedSet {
  optimized,  // the condition-number optimiser, any n
  table1,     // Nielsen et al. 2015 Table 1, n = 1, 2, 5, 10, 20
  table2,     // Table 2, images of a sphere (sphere mode), n = 1, 2, 5
  industry,   // Westlund and Meyer 2001, n = 5
  random,     // random reachable cells, any n
};

struct NamedSetInfo {
  NamedSet set;
  const char* name;
  std::vector<int> counts;  // the n it exists for; empty: any n
  bool point = true;        // a point-sampling set (false: sphere mode)
};

const std::vector<NamedSetInfo>& named_sets();
const NamedSetInfo* named_set(const std::string& name);  // nullptr for a file name
const char* set_name(NamedSet s);
// Whether the set has `n` directions.
bool set_has(const NamedSetInfo& s, int n);
// "n = 1, 2, 5, 10 or 20" (empty for any n).
std::string counts_text(const NamedSetInfo& s);
// The point-sampling sets' names, "optimized, table1, industry or random".
std::string point_set_names();

}  // namespace brdf
