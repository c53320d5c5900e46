#pragma once
#include <filesystem>
#include <string>

namespace brdf::cli {

// The file of a sub-model next to MODEL: "dir/name.ext" -> "dir/name.ROLE.ext" (Sec. 8 soft/specular).
inline std::filesystem::path sibling_model(const std::filesystem::path& model, const std::string& role) {
  std::filesystem::path p = model;
  p.replace_filename(model.stem().string() + "." + role + model.extension().string());
  return p;
}

}  // namespace brdf::cli
