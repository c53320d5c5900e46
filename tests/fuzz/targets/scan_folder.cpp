// The files of an earlier scan that gantryd reads back (gantryd/formats/scan_folder.h): a reference scan's
// report.json, a scan's plan.json on resume and a dry-run folder's run.json. Each reader gets the same
// document; each either accepts it or refuses it with an InputError.
#include "base/error.h"
#include "base/input_file.h"
#include "fuzz_target.h"
#include "gantryd/formats/scan_folder.h"

FUZZ_TARGET(scan_folder) {
  nlohmann::json doc;
  try {
    doc = brdf::parse_json_input(fuzz_bytes(data, size), "scan folder file", 16);
  } catch (const brdf::InputError&) {
    return 0;
  }
  try {
    if (const auto spec = gantry::daemon::simulated_material_spec(doc, "report.json"); spec && spec->empty()) __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  try {
    static const nlohmann::json planned = nlohmann::json::parse(R"([{"index": 0, "axes": {"light": 10.0}}])");
    gantry::daemon::require_same_poses(doc, planned, "plan.json");
    if (doc.at("poses") != planned) __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  try {
    for (const std::string& name : gantry::daemon::earlier_run_files(doc, "run.json"))
      if (name.empty() || name == ".." || name.find('/') != std::string::npos) __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  return 0;
}
