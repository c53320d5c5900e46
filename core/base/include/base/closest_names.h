#pragma once
// Suggestions for a mistyped name: the known names nearest to it by edit distance, for messages such
// as "unknown material \"blue-acrilyc\" (did you mean blue-acrylic?)".
#include <string>
#include <string_view>
#include <vector>

namespace brdf {

// The number of single-character insertions, deletions, substitutions and swaps of two neighbours
// that turn a into b (the optimal-string-alignment distance), ignoring letter case.
int edit_distance(std::string_view a, std::string_view b);

// At most `limit` names within a distance of max(2, |wanted| / 4) of `wanted`, nearest first (ties in
// the order given); names that contain `wanted` or start with it count as distance 1.
std::vector<std::string> closest_names(std::string_view wanted, const std::vector<std::string>& names, std::size_t limit = 3);

// " (did you mean a, b or c?)", or "" when no name is near.
std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& names);

}  // namespace brdf
