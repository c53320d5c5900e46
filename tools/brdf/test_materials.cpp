#include "test_materials.h"

#include <filesystem>

#include "base/error.h"
#include "brdf/analytic/samples.h"
#include "brdf/material_source.h"

namespace brdf::cli {

std::vector<std::unique_ptr<Material>> open_test_materials(const std::vector<std::string>& specs) {
  constexpr std::string_view kPrefix = "sample:";
  std::vector<std::unique_ptr<Material>> out;
  std::vector<std::filesystem::path> files;
  auto flush = [&] {
    if (files.empty()) return;
    for (auto& m : open_materials(files)) out.push_back(std::move(m));
    files.clear();
  };
  for (const std::string& s : specs) {
    if (s.rfind(kPrefix, 0) != 0 || std::filesystem::exists(s)) {
      files.emplace_back(s);
      continue;
    }
    flush();
    const std::string name = s.substr(kPrefix.size());
    auto m = analytic::reference_sample(name);
    if (!m) {
      std::string known;
      for (const auto& n : analytic::reference_sample_names()) known += (known.empty() ? "" : ", ") + n;
      throw InputError("test material \"" + s + "\": no reference sample \"" + name + "\" (known: " + known + ")");
    }
    out.push_back(std::make_unique<analytic::AnalyticMaterial>(std::move(*m)));
  }
  flush();
  require_unique_names(out);
  return out;
}

}  // namespace brdf::cli
