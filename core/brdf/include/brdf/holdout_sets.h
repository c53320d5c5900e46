#pragma once
// Named hold-out lists for `--holdout`.
#include <string>
#include <vector>

namespace brdf {

// The 10 test materials of Nielsen et al. 2015, Sec. 6.
const std::vector<std::string>& paper10();

// Resolves a `--holdout` value: "paper10" or a comma-separated list of material names.
std::vector<std::string> holdout_names(const std::string& value);

std::vector<std::string> split_commas(const std::string& s);

// A `-n` value: comma-separated integers in [1, 1000]. Throws InputError naming the bad entry.
std::vector<int> parse_ns(const std::string& s);

}  // namespace brdf
