#include "base/error.h"
#include "base/input_file.h"
#include "drivers/config/light_config.h"
#include "fuzz_target.h"

FUZZ_TARGET(light_protocol) {
  try {
    const auto j = brdf::parse_json_input(fuzz_bytes(data, size), "fuzz.json");
    const auto p = gantry::drivers::config::parse_light_protocol(j, "fuzz.json");
    std::smatch m;
    const std::string reply = "STAT OUT=1 LEVEL=50.0 ONTIME=1.0 FAULT=0";
    (void)std::regex_match(reply, m, p.status.reply);
  } catch (const brdf::InputError&) {
  }
  return 0;
}
