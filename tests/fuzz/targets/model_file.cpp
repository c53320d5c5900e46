// The model loader on a file in memory (a tmpfs file), its hashes resealed so that mutations reach
// the structural checks; a model that loads is queried.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "base/error.h"
#include "brdf/model_file.h"
#include "fuzz_target.h"

FUZZ_TARGET(model_file) {
  static const std::string path = "/dev/shm/gantry-fuzz-model-" + std::to_string(::getpid());
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    const std::string b = brdf::reseal_model_bytes(fuzz_bytes(data, size));
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
  try {
    const brdf::Model m = brdf::Model::open(path);
    if (m.cell_count() > 0) (void)m.q_row(m.cell_count() - 1)[m.components() - 1];
    (void)m.info().explained_variance.at(static_cast<std::size_t>(m.components()) - 1);
  } catch (const brdf::InputError&) {
  }
  std::remove(path.c_str());
  return 0;
}
