#pragma once
// Opening materials from files and folders: MERL `.binary` tables and `nbrdf-mlp-1` JSON networks.
#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include "brdf/material.h"
#include "brdf/merl_binary.h"

namespace brdf {

// A MERL `.binary` file, read when first needed (a table is 35 MB; training streams 100 of them) and
// released again by release(). Name = file stem. eval() returns the value of the containing cell.
// The constructor checks the file (a regular file of the right size and header); prepare() loads it.
class MerlFileMaterial final : public Material {
 public:
  explicit MerlFileMaterial(std::filesystem::path path);
  explicit MerlFileMaterial(std::string name, MerlTable table);

  const std::string& name() const override { return name_; }
  Rgb eval(const HalfDiff& hd) const override;
  void decode(std::span<const std::uint32_t> cells, float* out) const override;
  void release() const override;
  void prepare() const override { table(); }

 private:
  std::shared_ptr<const MerlTable> table() const;

  std::filesystem::path path_;
  std::string name_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const MerlTable> table_;
};

// Opens each path: a `.binary` file, a `.json` NBRDF file, or a folder of them (not recursive, sorted
// by file name so the order is deterministic). Throws InputError for a missing path, an unknown
// extension, an empty folder, or two materials with the same name.
std::vector<std::unique_ptr<Material>> open_materials(const std::vector<std::filesystem::path>& paths);

// Throws InputError naming the first material whose name an earlier one already has.
void require_unique_names(const std::vector<std::unique_ptr<Material>>& materials);

}  // namespace brdf
