#include "holdout_sets.h"

namespace brdf::cli {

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

}  // namespace brdf::cli
