// QC jobs through the scan job: early stop, the report's qc object, the reference kinds and the
// request's QC fields.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "base/input_file.h"
#include "brdf/dirs_file.h"
#include "gantryd/engine/qc_job.h"
#include "gantryd/engine/scan_job.h"
#include "catch_names.h"
#include "line_count.h"
#include "scratch.h"
#include "sim/world.h"
#include "gantryd/engine/truth_material.h"
#include "sim_config.h"

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
namespace d = gantry::daemon;

namespace {

fs::path qc_scratch(const std::string& name) { return test::scratch_folder("gantry-qc", name); }

d::ScanRequest qc_request(const std::string& part, const std::string& reference, int n) {
  d::ScanRequest r;
  r.name = "qc test";
  r.samples = n;
  r.restarts = 4;
  r.seed = 2;
  r.render = false;
  r.material = part;
  r.qc = d::QcRequest{};
  r.qc->reference = reference;
  r.qc->members = 40;
  return r;
}

d::ScanReport run(d::ScanSession& s, const d::ScanRequest& r, const fs::path& folder) {
  d::JobControl c;
  d::ScanJobOptions o;
  o.scan_id.assign("qc-t");
  o.folder = folder;
  return d::run_scan_job(s, r, c, o);
}

// A plain scan of `material` (no QC) into `folder`: a golden reference.
void golden_scan(d::ScanSession& s, const std::string& material, int n, const fs::path& folder) {
  auto r = qc_request(material, material, n);
  r.qc.reset();
  REQUIRE(run(s, r, folder).status == d::ScanState::complete);
}

}  // namespace

TEST_CASE("QC job: a clearly different part fails early, parks, and journals only what it measured", "[qc-job]") {
  d::ScanSession s(test::sim_config_path(), GANTRY_DEFAULT_MODEL);
  const fs::path early = qc_scratch("early"), full = qc_scratch("full");
  const auto r = qc_request("sample:orange-lacquer,tint=0.8/0.8/1", "sample:orange-lacquer", 12);
  const d::ScanReport e = run(s, r, early);
  REQUIRE(e.status == d::ScanState::complete);
  REQUIRE(e.qc_verdict);
  CHECK(*e.qc_verdict == "fail");
  CHECK(e.samples_done < e.samples_total);
  CHECK(test::line_count(early / "journal.jsonl") == static_cast<std::size_t>(e.samples_done));
  const nlohmann::json& q = e.json["qc"];
  CHECK(q["verdict"] == "fail");
  CHECK(q["stopped_early"] == true);
  CHECK(q["samples_used"] == e.samples_done);
  CHECK(q["reference"]["kind"] == "material");
  CHECK(q["truth"]["verdict"] == "fail");
  REQUIRE(q["criteria"].size() == 9);
  bool colour_failed = false;
  for (const auto& c : q["criteria"]) {
    CHECK(c["low"].get<double>() <= c["value"].get<double>());
    CHECK(c["value"].get<double>() <= c["high"].get<double>());
    if (c["name"].get<std::string>().rfind("dE00", 0) == 0 && c["state"] == "fail") colour_failed = true;
  }
  CHECK(colour_failed);
  // Stopped after two looks in a row said fail; with one look, at the first that did.
  CHECK(q["confirm"] == 2);
  const auto& steps = q["steps"];
  REQUIRE(steps.size() >= 2);
  CHECK(steps[steps.size() - 1]["verdict"] == "fail");
  CHECK(steps[steps.size() - 2]["verdict"] == "fail");
  int first_fail = 0;
  for (const auto& st : steps)
    if (st["verdict"] == "fail") {
      first_fail = st["samples"].get<int>();
      break;
    }
  {
    auto once = r;
    once.qc->confirm = 1;
    const fs::path one = qc_scratch("one");
    const d::ScanReport o = run(s, once, one);
    CHECK(o.samples_done == first_fail);
    CHECK(*o.qc_verdict == "fail");
    fs::remove_all(one);
  }
  // Decided against the reference material's own values at the part's directions.
  CHECK(q["reference_samples_compared"] == e.samples_done);
  CHECK(q["reference_exact_figures"]["lab"].size() == 6);
  {
    // The same material is never failed, though the model follows it only roughly from few samples:
    // the comparison at the same directions cancels what the model misses. A pass only at the end.
    const fs::path same = qc_scratch("same");
    const d::ScanReport p = run(s, qc_request("sample:orange-lacquer", "sample:orange-lacquer", 12), same);
    REQUIRE(p.status == d::ScanState::complete);
    CHECK(p.json["qc"]["truth"]["verdict"] == "pass");
    for (const auto& st : p.json["qc"]["steps"]) {
      CHECK(st["verdict"] != "fail");
      if (st["verdict"] == "pass") CHECK(st["samples"] == 12);
    }
    fs::remove_all(same);
  }
  CHECK(fs::exists(early / "reconstruction.binary"));
  // The report on disk is the one returned.
  CHECK(brdf::read_json_input(early / "report.json", "report")["qc"]["verdict"] == "fail");
  // The gantry parked at home: the next job starts from there (and measures every pose without early stop).
  auto r2 = r;
  r2.qc->early_stop = false;
  const d::ScanReport f = run(s, r2, full);
  REQUIRE(f.status == d::ScanState::complete);
  CHECK(f.samples_done == f.samples_total);
  CHECK(*f.qc_verdict == "fail");
  CHECK(f.json["qc"]["stopped_early"] == false);
  CHECK(f.json["qc"]["steps"].size() == static_cast<std::size_t>(f.samples_total - r.qc->min_samples + 1));
  fs::remove_all(early);
  fs::remove_all(full);
}

TEST_CASE("QC job: an earlier scan's folder is a reference, a bad reference is refused before anything moves", "[qc-job]") {
  d::ScanSession s(test::sim_config_path(), GANTRY_DEFAULT_MODEL);
  const fs::path ref = qc_scratch("ref"), part = qc_scratch("part"), bad = qc_scratch("bad");
  golden_scan(s, "sample:orange-lacquer", 8, ref);
  auto r = qc_request("sample:orange-lacquer", ref.string(), 8);
  r.qc->min_samples = 8;
  const d::ScanReport p = run(s, r, part);
  REQUIRE(p.status == d::ScanState::complete);
  CHECK(p.json["qc"]["reference"]["kind"] == "scan");
  CHECK(p.json["qc"]["reference"]["samples"] == 8);
  CHECK(p.json["qc"]["steps"].size() == 1);
  // The same material, the same directions: the colour differences are small.
  for (const auto& c : p.json["qc"]["criteria"])
    if (c["name"].get<std::string>().rfind("dE00", 0) == 0) CHECK(c["value"].get<double>() < 1.0);

  const auto before = s.devices().sim_world->true_positions();
  auto missing = qc_request("sample:orange-lacquer", (bad / "nothing-here").string(), 8);
  CHECK_THROWS_WITH(run(s, missing, bad), Contains("qc/reference"));
  fs::create_directories(bad / "empty-scan");
  std::ofstream(bad / "empty-scan" / "samples.json") << R"({"samples": []})";
  auto empty = qc_request("sample:orange-lacquer", (bad / "empty-scan").string(), 8);
  CHECK_THROWS_WITH(run(s, empty, bad), Contains("qc/reference") && Contains("samples.json") && Contains("/samples"));
  CHECK(!fs::exists(bad / "journal.jsonl"));
  CHECK(s.devices().sim_world->true_positions() == before);  // nothing moved
  fs::remove_all(ref);
  fs::remove_all(part);
  fs::remove_all(bad);
}

TEST_CASE("QC job against a scan: a different part fails on the directions both measured, before the plan ends", "[qc-job]") {
  d::ScanSession s(test::sim_config_path(), GANTRY_DEFAULT_MODEL);
  const fs::path ref = qc_scratch("scan-ref"), same = qc_scratch("scan-same"), other = qc_scratch("scan-other");
  golden_scan(s, "sample:orange-lacquer", 12, ref);

  const d::ScanReport f = run(s, qc_request("sample:orange-lacquer,tint=0.8/0.8/1", ref.string(), 12), other);
  REQUIRE(f.status == d::ScanState::complete);
  const nlohmann::json& q = f.json["qc"];
  CHECK(q["verdict"] == "fail");
  CHECK(q["truth"]["verdict"] == "fail");
  CHECK(f.samples_done < f.samples_total);
  // Decided against the reference's samples at the part's directions, one for each of the part's.
  CHECK(q["reference"]["samples"] == 12);
  CHECK(q["reference_samples_compared"] == f.samples_done);
  CHECK(q["steps"].back()["reference_samples"] == f.samples_done);

  // The same material with other noise is never failed, at any look; a pass needs the whole reference.
  const d::ScanReport p = run(s, qc_request("sample:orange-lacquer", ref.string(), 12), same);
  REQUIRE(p.status == d::ScanState::complete);
  CHECK(p.json["qc"]["verdict"] != "fail");
  for (const auto& st : p.json["qc"]["steps"]) {
    CHECK(st["verdict"] != "fail");
    if (st["verdict"] == "pass") CHECK(st["reference_samples"] == 12);
  }
  fs::remove_all(ref);
  fs::remove_all(same);
  fs::remove_all(other);
}

TEST_CASE("QC evaluator: a pass waits for the last look, and the same samples are looked at again when they are the last", "[qc-job]") {
  d::ScanSession s(test::sim_config_path(), GANTRY_DEFAULT_MODEL);
  const fs::path scan = qc_scratch("evaluator");
  golden_scan(s, "sample:orange-lacquer", 12, scan);
  const auto samples = brdf::read_samples(scan / "samples.json");
  REQUIRE(samples.size() == 12);

  d::QcRequest q = *qc_request("sample:orange-lacquer", "sample:orange-lacquer", 12).qc;
  const std::string spec = "sample:orange-lacquer";
  d::QcEvaluator ev(s.qc_predictor(), q, d::material_reference(spec, d::open_truth_material(spec)), brdf::Pipeline::best, nullptr);
  // Samples left to measure: a pass is held (undecided), whatever the samples so far show.
  CHECK_FALSE(ev.update(samples, false));
  CHECK(ev.verdict() == brdf::qc::Verdict::undecided);
  CHECK(ev.report(12)["steps"].size() == 1);
  // The scan ended there (its other poses failed, say): the same samples, now the last look.
  ev.update(samples, true);
  CHECK(ev.verdict() == brdf::qc::Verdict::pass);
  const nlohmann::json r = ev.report(12);
  REQUIRE(r["steps"].size() == 1);
  CHECK(r["steps"][0]["verdict"] == "pass");
  CHECK(r["reference_samples_compared"] == 12);
  // Nothing new: no further look.
  CHECK_FALSE(ev.update(samples, true));
  CHECK(ev.report(12)["steps"].size() == 1);
  fs::remove_all(scan);
}

TEST_CASE("QC request: fields, tolerances and angles are checked by name, value and bound", "[qc-job]") {
  nlohmann::json j = {{"name", "x"}, {"samples", 10}, {"qc", {{"reference", "analytic:1"}}}};
  const d::ScanRequest ok = d::scan_request_from_json(j);
  REQUIRE(ok.qc);
  CHECK(ok.qc->early_stop);
  CHECK(*ok.qc->tolerances.delta_e00[0] == 2.0);
  // Round trip through the request's own JSON.
  CHECK(d::to_json(d::scan_request_from_json(d::to_json(ok))) == d::to_json(ok));
  auto refused = [&](nlohmann::json qc, const std::string& field) {
    nlohmann::json b = j;
    b["qc"] = qc;
    try {
      d::scan_request_from_json(b);
      FAIL("accepted " << qc.dump());
    } catch (const d::RequestError& e) {
      CHECK(e.field() == field);
    }
  };
  refused({{"tolerances", {{"delta_e00", 1.0}}}}, "qc/reference");
  refused({{"reference", "a"}, {"colour", 1}}, "qc/colour");
  refused({{"reference", "a"}, {"tolerances", {{"delta_e00", {{"16", 1.0}}}}}}, "qc/tolerances/delta_e00/16");
  refused({{"reference", "a"}, {"tolerances", {{"delta_e00", {{"15", -1.0}}}}}}, "qc/tolerances/delta_e00/15");
  refused({{"reference", "a"}, {"tolerances", {{"gloss_gu", "5"}}}}, "qc/tolerances/gloss_gu");
  refused({{"reference", "a"}, {"tolerances", {{"coverage", 1.0}}}}, "qc/tolerances/coverage");
  refused({{"reference", "a"}, {"min_samples", 11}}, "qc/min_samples");
  refused({{"reference", "a"}, {"confirm", 0}}, "qc/confirm");
  refused({{"reference", "a"}, {"confirm", 11}}, "qc/confirm");
  refused({{"reference", "a"}, {"members", 5}}, "qc/members");
  refused({{"reference", ""}}, "qc/reference");
  nlohmann::json partial = j;
  partial["qc"]["tolerances"] = {{"delta_e00", {{"-15", 4.0}, {"110", nullptr}}}, {"gloss_gu", 3.0}};
  const d::ScanRequest p = d::scan_request_from_json(partial);
  CHECK(*p.qc->tolerances.delta_e00[0] == 4.0);
  CHECK(!p.qc->tolerances.delta_e00[5]);
  CHECK(*p.qc->tolerances.delta_e00[1] == 2.0);
  CHECK(*p.qc->tolerances.gloss_gu[2] == 3.0);
}

TEST_CASE("Simulated part variations: tint and roughness change the material, bad ones are refused", "[qc-job]") {
  const auto base = d::open_truth_material("analytic:1002");
  const auto tinted = d::open_truth_material("analytic:1002,tint=1.2/1/1");
  const auto rough = d::open_truth_material("analytic:1002,roughness=2");
  const brdf::HalfDiff diffuse{0.6, 0.5, 1.0}, peak{0.0, 0.3, 0.0};
  CHECK(tinted->eval(diffuse)[0] > 1.1 * base->eval(diffuse)[0]);
  CHECK(tinted->eval(diffuse)[1] == Approx(base->eval(diffuse)[1]));
  CHECK(rough->eval(peak)[1] < base->eval(peak)[1]);
  CHECK_THROWS_WITH(d::open_truth_material("analytic:1002,tint=1/1"), Contains("R/G/B"));
  CHECK_THROWS_WITH(d::open_truth_material("analytic:1002,roughness=50"), Contains("[0.05, 20]"));
  CHECK_THROWS_WITH(d::open_truth_material("analytic:1002,shine=2"), Contains("unknown variation"));
}

TEST_CASE("Reference samples: named, not from the generator, varied like analytic parts", "[qc-job]") {
  const auto lacquer = d::open_truth_material("sample:orange-lacquer");
  CHECK(lacquer->name() == "sample-orange-lacquer");
  const brdf::HalfDiff diffuse{0.6, 0.5, 1.0};
  const auto rgb = lacquer->eval(diffuse);
  CHECK(rgb[0] > 3 * rgb[2]);  // orange
  CHECK(d::open_truth_material("sample:orange-lacquer,tint=1/1/2")->eval(diffuse)[2] > 1.5 * rgb[2]);
  for (const char* name : {"sample:brushed-steel", "sample:grey-felt"}) {
    const auto m = d::open_truth_material(name);
    for (double x : m->eval(diffuse)) CHECK((std::isfinite(x) && x > 0));
  }
  CHECK_THROWS_WITH(d::open_truth_material("sample:velvet"), Contains("no reference sample \"velvet\"") && Contains("orange-lacquer"));
  CHECK(std::string(d::kDefaultMaterial) == "sample:orange-lacquer");
}
