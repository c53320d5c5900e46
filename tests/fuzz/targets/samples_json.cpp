#include "base/error.h"
#include "brdf/dirs_file.h"
#include "fuzz_target.h"

FUZZ_TARGET(samples_json) {
  try {
    brdf::parse_samples(fuzz_bytes(data, size), "fuzz.json");
  } catch (const brdf::InputError&) {
  }
  return 0;
}
