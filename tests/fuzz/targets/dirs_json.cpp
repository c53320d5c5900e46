#include "base/error.h"
#include "brdf/dirs_file.h"
#include "fuzz_target.h"

FUZZ_TARGET(dirs_json) {
  try {
    brdf::parse_dirs(fuzz_bytes(data, size), "fuzz.json");
  } catch (const brdf::InputError&) {
  }
  return 0;
}
