#include "brdf/material_source.h"

#include <algorithm>
#include <set>

#include "base/error.h"
#include "brdf/merl_grid.h"
#include "brdf/nbrdf.h"

namespace brdf {

void Material::decode(std::span<const std::uint32_t> cells, float* out) const {
  const std::size_t n = cells.size();
  for (std::size_t q = 0; q < n; ++q) {
    const Rgb v = eval(merl::cell_angles(merl::cell_of(cells[q])));
    for (int c = 0; c < 3; ++c) out[c * n + q] = static_cast<float>(v[c]);
  }
}

MerlFileMaterial::MerlFileMaterial(std::filesystem::path path)
    : path_(std::move(path)), name_(path_.stem().string()) {
  check_merl_binary(path_);
}

MerlFileMaterial::MerlFileMaterial(std::string name, MerlTable table)
    : name_(std::move(name)), table_(std::make_shared<const MerlTable>(std::move(table))) {}

std::shared_ptr<const MerlTable> MerlFileMaterial::table() const {
  std::lock_guard lock(mutex_);
  if (!table_) table_ = std::make_shared<const MerlTable>(read_merl_binary(path_));
  return table_;
}

void MerlFileMaterial::release() const {
  std::lock_guard lock(mutex_);
  if (!path_.empty()) table_.reset();
}

Rgb MerlFileMaterial::eval(const HalfDiff& hd) const {
  const auto t = table();
  const std::size_t l = merl::linear_index(merl::lookup(hd));
  return {t->fr(0, l), t->fr(1, l), t->fr(2, l)};
}

void MerlFileMaterial::decode(std::span<const std::uint32_t> cells, float* out) const {
  const auto t = table();
  const std::size_t n = cells.size();
  for (int c = 0; c < 3; ++c)
    for (std::size_t q = 0; q < n; ++q) out[c * n + q] = static_cast<float>(t->fr(c, cells[q]));
}

namespace {

void open_file(const std::filesystem::path& p, std::vector<std::unique_ptr<Material>>& out) {
  const std::string ext = p.extension().string();
  if (ext == ".binary")
    out.push_back(std::make_unique<MerlFileMaterial>(p));
  else if (ext == ".json")
    out.push_back(std::make_unique<NbrdfMaterial>(NbrdfMaterial::load(p)));
  else
    throw InputError(p.string() + ": unknown material file type \"" + ext +
                     "\" (expected .binary for MERL or .json for nbrdf-mlp-1)");
}

}  // namespace

std::vector<std::unique_ptr<Material>> open_materials(const std::vector<std::filesystem::path>& paths) {
  std::vector<std::unique_ptr<Material>> out;
  for (const auto& p : paths) {
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".binary" || ext == ".json")) files.push_back(e.path());
      }
      if (files.empty()) throw InputError(p.string() + ": folder holds no .binary or .json material");
      std::sort(files.begin(), files.end());
      for (const auto& f : files) open_file(f, out);
    } else if (std::filesystem::exists(p, ec)) {
      open_file(p, out);  // the input layer refuses what is not a regular file
    } else {
      throw InputError(p.string() + ": no such material file or folder");
    }
  }
  require_unique_names(out);
  return out;
}

void require_unique_names(const std::vector<std::unique_ptr<Material>>& materials) {
  std::set<std::string> seen;
  for (const auto& m : materials)
    if (!seen.insert(m->name()).second) throw InputError("material \"" + m->name() + "\" is given twice");
}

}  // namespace brdf
