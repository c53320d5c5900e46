#pragma once
// A QC job's report for the customer, in the terms of a multi-angle spectrophotometer and a gloss
// meter, from its report.json (docs/qc.md, "The report"): qc-report.html (one page, printable, no
// scripts) and qc-report.csv (the same table for a spreadsheet or a LIMS). Per aspecular angle the
// part's and the reference's L*, a*, b*, the differences dL*, da*, db* and CIEDE2000 with its interval,
// tolerance, margin and state; per gloss angle the gloss in GU of both, the difference with its
// interval, tolerance, margin and state; the part, the reference, operator, date (UTC), samples used,
// why the job stopped, and for an undecided verdict what would decide it.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace gantry::daemon {

// What would decide an undecided verdict, from the QC section's criteria and sample counts: the
// criteria whose interval holds the tolerance, and more samples or a reference scanned with more.
std::string qc_advice(const nlohmann::json& qc);
// Why the job stopped measuring, in words.
std::string qc_stop_reason(const nlohmann::json& qc);

// Whether the printed intervals hold the truth, on the simulated gantry: of a job's criteria, how
// many have a true value (report qc.truth.criteria, the part's truth against the reference's) inside
// their [low, high], colour (dE00) and gloss apart. Zero counts when the report has no truth.
struct QcCoverage {
  int colour_covered = 0, colour_total = 0, gloss_covered = 0, gloss_total = 0;
  // The CIEDE2000 criteria whose true value is within twice their tolerance: where a verdict turns.
  int colour_near_covered = 0, colour_near_total = 0;
  QcCoverage& operator+=(const QcCoverage& o);
};
QcCoverage qc_interval_coverage(const nlohmann::json& qc);

// Writes folder/qc-report.html and folder/qc-report.csv from a complete QC job's report.json
// content; `date` is when it ended (UTC ISO 8601).
void write_qc_reports(const std::filesystem::path& folder, const nlohmann::json& report, const std::string& date);

}  // namespace gantry::daemon
