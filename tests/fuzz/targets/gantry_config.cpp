// A gantry description: parsed, then kinematics and constraints (footprints, resolution) built on it.
#include "base/error.h"
#include "base/input_file.h"
#include "fuzz_target.h"
#include "gantry/config.h"
#include "gantry/constraints.h"
#include "gantry/kinematics.h"

FUZZ_TARGET(gantry_config) {
  try {
    const auto j = brdf::parse_json_input(fuzz_bytes(data, size), "fuzz.json");
    const gantry::GantryConfig g = gantry::parse_gantry_config(j, "fuzz.json");
    const gantry::Kinematics k(g);
    const gantry::Constraints c(k);
    (void)c.check_axes(k.home());
  } catch (const brdf::InputError&) {
  }
  return 0;
}
