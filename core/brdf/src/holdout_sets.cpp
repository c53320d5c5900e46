#include "brdf/holdout_sets.h"

#include "base/error.h"

namespace brdf {

const std::vector<std::string>& paper10() {
  static const std::vector<std::string> names = {
      "black-soft-plastic", "blue-acrylic",  "blue-metallic-paint2", "green-fabric",     "light-red-paint",
      "pink-jasper",        "silver-metallic-paint", "specular-violet-phenolic", "two-layer-silver", "white-fabric"};
  return names;
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::vector<std::string> holdout_names(const std::string& value) {
  if (value == "paper10") return paper10();
  return split_commas(value);
}

std::vector<int> parse_ns(const std::string& s) {
  std::vector<int> out;
  for (const auto& t : split_commas(s)) {
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || v < 1 || v > 1000) throw InputError("-n: \"" + t + "\" is not an integer in [1, 1000]");
    out.push_back(v);
  }
  if (out.empty()) throw InputError("-n: no value");
  return out;
}

}  // namespace brdf
