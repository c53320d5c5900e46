#include "base/error.h"
#include "brdf/nbrdf.h"
#include "fuzz_target.h"

FUZZ_TARGET(nbrdf_json) {
  try {
    const auto m = brdf::NbrdfMaterial::parse(fuzz_bytes(data, size), "fuzz.json");
    (void)m.eval({0.1, 0.2, 0.3});
  } catch (const brdf::InputError&) {
  }
  return 0;
}
