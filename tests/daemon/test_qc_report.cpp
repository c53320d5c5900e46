#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "gantryd/engine/qc_report.h"
#include "scratch.h"

namespace d = gantry::daemon;
using Catch::Matchers::Contains;

namespace {

nlohmann::json qc_criterion_json(const std::string& name, double value, double low, double high, double tol, const std::string& state) {
  return {{"name", name}, {"value", value}, {"low", low}, {"high", high}, {"tolerance", tol}, {"margin", tol - value}, {"state", state}};
}

// A QC report.json of two colour angles and one gloss angle, a hostile part name.
nlohmann::json qc_report_json(const std::string& verdict) {
  nlohmann::json qc = {
      {"verdict", verdict}, {"samples_used", 20}, {"samples_planned", 20}, {"stopped_early", false}, {"confirm", 2},
      {"reference", {{"kind", "scan"}, {"name", "golden-blue"}, {"spec", "20261217-171826-001"}, {"samples", 12}}},
      {"uncertainty", {{"coverage", 0.95}, {"members", 100}, {"model_residual", 0.04}}},
      {"aspecular_deg", {-15.0, 45.0}}, {"gloss_angles_deg", {60.0}},
      {"figures", {{"lab", {{52.5, 16.6, 31.5}, {37.3, 16.6, 19.2}}}, {"gloss_gu", {0.75}}}},
      {"reference_figures", {{"lab", {{50.0, 16.0, 30.0}, {37.0, 16.5, 19.0}}}, {"gloss_gu", {0.70}}}},
      {"criteria",
       {qc_criterion_json("dE00@-15", 2.13, 2.01, 2.29, 2.0, "fail"), qc_criterion_json("dE00@45", 1.9, 1.6, 2.3, 2.0, "undecided"),
        qc_criterion_json("gloss@60", 0.05, 0.0, 0.4, 5.0, "pass")}}};
  return {{"name", "<script>alert(1)</script>, \"part\" 12"}, {"scan", "20261218-090000-004"}, {"operator", "=HYPERLINK(\"x\")"}, {"qc", qc}};
}

std::string read_whole_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("QC report: HTML and CSV in a QC engineer's terms, every text escaped", "[qc][report]") {
  const auto dir = test::scratch_folder("gantry-qc-report", "html-csv");
  d::write_qc_reports(dir, qc_report_json("fail"), "2026-12-18T09:30:00Z");
  const std::string h = read_whole_file(dir / "qc-report.html"), c = read_whole_file(dir / "qc-report.csv");
  // The part's name is shown, never run.
  CHECK_THAT(h, !Contains("<script>") && Contains("&lt;script&gt;alert(1)&lt;/script&gt;, &quot;part&quot; 12"));
  CHECK_THAT(h, Contains("class=\"verdict fail\"") && Contains("golden-blue, 12 samples") && Contains("2026-12-18T09:30:00Z"));
  // Per angle: part and reference L* a* b*, dL* da* db*, dE00 with its interval, tolerance, margin, state.
  CHECK_THAT(h, Contains("<tr><td>-15</td><td>52.50</td><td>16.60</td><td>31.50</td><td>50.00</td><td>16.00</td><td>30.00</td>"
                         "<td>2.50</td><td>0.60</td><td>1.50</td><td>2.13</td><td>[2.01, 2.29]</td><td>2.00</td><td>-0.13</td>"
                         "<td class=\"t fail\">fail</td></tr>"));
  CHECK_THAT(h, Contains("<tr><td>60</td><td>0.8</td><td>0.7</td><td>0.1</td><td>[0.0, 0.4]</td><td>5.0</td><td>5.0</td>"));
  CHECK_THAT(h, Contains("every planned sample measured (20)"));
  // CSV: quoted where needed, a formula-looking operator defused, one line per quantity.
  CHECK_THAT(c, Contains("part,\"<script>alert(1)</script>, \"\"part\"\" 12\"\r\n"));
  CHECK_THAT(c, Contains("operator,\"'=HYPERLINK(\"\"x\"\")\"\r\n"));
  CHECK_THAT(c, Contains("kind,angle_deg,quantity,part,reference,difference,low,high,tolerance,margin,state\r\n"));
  CHECK_THAT(c, Contains("colour,-15,L*,52.500,50.000,2.500,,,,,\r\n"));
  CHECK_THAT(c, Contains("colour,-15,dE00,,,2.130,2.010,2.290,2.000,-0.130,fail\r\n"));
  CHECK_THAT(c, Contains("gloss,60,GU,0.75,0.70,0.05,0.00,0.40,5.00,4.95,pass\r\n"));
}

TEST_CASE("QC report: an undecided verdict says what would decide it, a decided one gives no advice", "[qc][report]") {
  const std::string advice = d::qc_advice(qc_report_json("undecided")["qc"]);
  CHECK_THAT(advice, Contains("dE00@45 [1.60, 2.30] holds its tolerance 2.00"));
  CHECK_THAT(advice, Contains("more samples (it had 20)") && Contains("a reference scanned with more samples (it has 12)"));
  CHECK(d::qc_advice(qc_report_json("fail")["qc"]).empty());
  auto early = qc_report_json("pass")["qc"];
  early["stopped_early"] = true;
  early["samples_used"] = 7;
  CHECK(d::qc_stop_reason(early) == "stopped early after 7 of 20 samples: the verdict held for 2 assessments in a row");
  // A report without its QC figures (older, or cut) leaves blanks, never throws.
  CHECK_NOTHROW(d::write_qc_reports(test::scratch_folder("gantry-qc-report", "empty"), nlohmann::json::object(), "2026-12-18T09:30:00Z"));
}

TEST_CASE("QC report: interval coverage counts the true values inside the printed intervals", "[qc][report]") {
  auto qc = qc_report_json("fail")["qc"];
  CHECK(d::qc_interval_coverage(qc).colour_total == 0);  // no truth: nothing to count
  qc["truth"]["criteria"] = {qc_criterion_json("dE00@-15", 2.2, 0, 0, 2, "fail"), qc_criterion_json("dE00@45", 2.5, 0, 0, 2, "fail"),
                             qc_criterion_json("gloss@60", 0.3, 0, 0, 5, "pass")};
  const auto c = d::qc_interval_coverage(qc);
  // 2.2 in [2.01, 2.29]; 2.5 not in [1.6, 2.3]; 0.3 in [0.0, 0.4].
  CHECK(c.colour_covered == 1);
  CHECK(c.colour_total == 2);
  CHECK(c.gloss_covered == 1);
  CHECK(c.gloss_total == 1);
}
