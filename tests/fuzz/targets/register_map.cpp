#include "base/error.h"
#include "base/input_file.h"
#include "drivers/config/modbus_config.h"
#include "fuzz_target.h"

FUZZ_TARGET(register_map) {
  try {
    const auto j = brdf::parse_json_input(fuzz_bytes(data, size), "fuzz.json");
    const auto m = gantry::drivers::config::parse_register_map(j, "fuzz.json");
    (void)m.alarm_text(0x10);
  } catch (const brdf::InputError&) {
  }
  return 0;
}
