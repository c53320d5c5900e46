#include "base/error.h"
#include "brdf/merl_binary.h"
#include "fuzz_target.h"

FUZZ_TARGET(merl_binary) {
  try {
    brdf::parse_merl_binary(fuzz_bytes(data, size), "fuzz.binary");
  } catch (const brdf::InputError&) {
  }
  return 0;
}
