// A scan's journal (journal.jsonl) read back on resume, against the default simulated gantry's axes.
#include <filesystem>

#include "base/error.h"
#include "fuzz_target.h"
#include "gantry/config.h"
#include "gantryd/formats/journal.h"

FUZZ_TARGET(journal) {
  static const gantry::GantryConfig g =
      gantry::load_gantry_config((std::filesystem::path(GANTRY_SOURCE_DIR) / "config" / "sim.json").string());
  try {
    const auto j = gantry::daemon::parse_journal(fuzz_bytes(data, size), g, 40, "journal.jsonl");
    if (j.valid_bytes > size) __builtin_trap();
    for (const auto& s : j.samples)
      if (s.index < 0 || s.index >= 40) __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  return 0;
}
