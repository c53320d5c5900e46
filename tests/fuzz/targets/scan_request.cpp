// A scan request (the service's POST /api/v1/scans body, a scan folder's request.json), QC fields and
// tolerances (a --tolerances file) included.
#include "base/error.h"
#include "base/input_file.h"
#include "fuzz_target.h"
#include "gantryd/formats/scan_request.h"

FUZZ_TARGET(scan_request) {
  try {
    const auto r = gantry::daemon::scan_request_from_json(brdf::parse_json_input(fuzz_bytes(data, size), "request body", 16));
    // What is accepted survives its own JSON form.
    const auto back = gantry::daemon::scan_request_from_json(gantry::daemon::to_json(r));
    if (back.name != r.name || back.samples != r.samples || back.seed != r.seed) __builtin_trap();
    if (back.qc.has_value() != r.qc.has_value()) __builtin_trap();
    if (r.qc && (back.qc->reference != r.qc->reference || back.qc->tolerances.delta_e00 != r.qc->tolerances.delta_e00 ||
                 back.qc->tolerances.gloss_gu != r.qc->tolerances.gloss_gu || back.qc->min_samples != r.qc->min_samples ||
                 back.qc->confirm != r.qc->confirm))
      __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  return 0;
}
