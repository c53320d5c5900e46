#pragma once
// The materials a `brdf` command is given to test against: files and folders (material_source.h), and
// `sample:NAME`, a hand-written reference sample (brdf/analytic/samples.h), such as the main job's
// `sample:orange-lacquer`. A path that exists is always read as a file, whatever its name.
#include <memory>
#include <string>
#include <vector>

#include "brdf/material.h"

namespace brdf::cli {

// In the order given. Throws InputError for an unknown sample (listing the known ones), for what
// open_materials() refuses, and for two materials with the same name.
std::vector<std::unique_ptr<Material>> open_test_materials(const std::vector<std::string>& specs);

}  // namespace brdf::cli
