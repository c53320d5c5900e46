#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "base/input_file.h"
#include "gantryd/engine/scan_job.h"
#include "gantryd/formats/journal.h"
#include "catch_names.h"
#include "line_count.h"
#include "scratch.h"
#include "sim_config.h"

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
namespace d = gantry::daemon;

namespace {

fs::path job_scratch(const std::string& name) { return test::scratch_folder("gantry-job", name); }

d::ScanRequest request(int n = 8) {
  d::ScanRequest r;
  r.name = "job test";
  r.samples = n;
  r.restarts = 4;
  r.seed = 2;
  r.render = false;
  return r;
}

std::unique_ptr<d::ScanSession> session(std::uint64_t sim_seed = 1) {
  return std::make_unique<d::ScanSession>(test::sim_config_path(), GANTRY_DEFAULT_MODEL,
                                          d::BackendOptions{}, sim_seed);
}

// Stops the job with `kind` once `at` samples are measured.
d::ScanReport run_until(d::ScanSession& s, const d::ScanRequest& r, const fs::path& folder, int at, d::StopKind kind,
                        bool resume = false) {
  d::JobControl c;
  d::ScanJobOptions o;
  o.scan_id.assign("job-t");
  o.folder = folder;
  o.resume = resume;
  o.on_progress = [&](const d::ScanProgress& p) {
    if (at >= 0 && p.done >= at) c.stop(kind);
  };
  return d::run_scan_job(s, r, c, o);
}

}  // namespace

TEST_CASE("scan job: an aborted scan keeps its journal, and resuming it gives the uninterrupted result", "[job]") {
  const auto r = request(8);
  const fs::path full = job_scratch("full"), cut = job_scratch("cut");
  auto s1 = session();
  const d::ScanReport ref = run_until(*s1, r, full, -1, d::StopKind::none);
  REQUIRE(ref.status == d::ScanState::complete);
  REQUIRE(ref.mapped_rmse);
  CHECK(test::line_count(full / "journal.jsonl") == 8);

  auto s2 = session();
  const d::ScanReport part = run_until(*s2, r, cut, 3, d::StopKind::abort);
  CHECK(part.status == d::ScanState::aborted);
  CHECK(part.samples_done == 3);
  CHECK(test::line_count(cut / "journal.jsonl") == 3);
  CHECK(fs::exists(cut / "report.json"));
  CHECK(!fs::exists(cut / "reconstruction.binary"));

  // A new session, as after a restart, with another noise seed.
  auto s3 = session(7);
  const d::ScanReport rest = run_until(*s3, r, cut, -1, d::StopKind::none, true);
  REQUIRE(rest.status == d::ScanState::complete);
  CHECK(rest.resumed_samples == 3);
  CHECK(rest.samples_done == 8);
  CHECK(test::line_count(cut / "journal.jsonl") == 8);
  INFO("uninterrupted " << *ref.mapped_rmse << ", resumed " << *rest.mapped_rmse);
  CHECK(std::abs(*rest.mapped_rmse - *ref.mapped_rmse) < 0.02 + 0.1 * *ref.mapped_rmse);
  CHECK(rest.json["samples"].size() == 8);
  int resumed = 0;
  for (const auto& smp : rest.json["samples"]) resumed += smp["resumed"].get<bool>();
  CHECK(resumed == 3);
}

TEST_CASE("scan job: a journal line cut short by a crash is dropped on resume", "[job]") {
  const auto r = request(6);
  const fs::path f = job_scratch("torn");
  auto s1 = session();
  REQUIRE(run_until(*s1, r, f, 2, d::StopKind::shutdown).status == d::ScanState::interrupted);
  std::ofstream(f / "journal.jsonl", std::ios::app) << R"({"index": 4, "planned_dir)";
  auto s2 = session();
  const auto rest = run_until(*s2, r, f, -1, d::StopKind::none, true);
  REQUIRE(rest.status == d::ScanState::complete);
  CHECK(rest.resumed_samples == 2);
  CHECK(test::line_count(f / "journal.jsonl") == 6);
}

TEST_CASE("scan job: resuming refuses a plan that changed and a journal that is not of this plan", "[job]") {
  const fs::path f = job_scratch("changed");
  auto s1 = session();
  REQUIRE(run_until(*s1, request(6), f, 2, d::StopKind::abort).status == d::ScanState::aborted);
  auto s2 = session();
  CHECK_THROWS_WITH(run_until(*s2, request(7), f, -1, d::StopKind::none, true), Contains("not resumable"));
  std::ofstream(f / "journal.jsonl", std::ios::app) << "{\"index\": 1}\n";
  CHECK_THROWS_WITH(run_until(*s2, request(6), f, -1, d::StopKind::none, true), Contains("journal.jsonl line 3: planned_direction: missing"));
  // A fresh scan never appends to a journal already there.
  CHECK_THROWS_WITH(run_until(*s2, request(6), f, -1, d::StopKind::none, false), Contains("a journal is already there"));
}

TEST_CASE("scan job: pause holds the scan after the current sample until resumed", "[job]") {
  const fs::path f = job_scratch("pause");
  auto s = session();
  d::JobControl c;
  std::atomic<bool> saw_pause{false};
  std::atomic<int> done_at_pause{-1};
  d::ScanJobOptions o;
  o.scan_id.assign("job-p");
  o.folder = f;
  o.on_progress = [&](const d::ScanProgress& p) {
    if (p.stage == "measuring" && p.done == 2 && !c.paused() && !saw_pause) c.pause();
    if (p.stage == "paused") {
      saw_pause = true;
      done_at_pause = p.done;
    }
  };
  std::thread resumer([&] {
    while (!saw_pause) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    c.resume();
  });
  const auto r = d::run_scan_job(*s, request(5), c, o);
  resumer.join();
  CHECK(r.status == d::ScanState::complete);
  CHECK(done_at_pause == 2);
}

TEST_CASE("scan job: directions for the same request come from the cache, skipped work and computing time are reported", "[job]") {
  auto s = session();
  const auto r = request(5);
  const auto a = run_until(*s, r, job_scratch("cache-a"), -1, d::StopKind::none);
  const auto b = run_until(*s, r, job_scratch("cache-b"), -1, d::StopKind::none);
  REQUIRE(a.status == d::ScanState::complete);
  REQUIRE(b.status == d::ScanState::complete);
  CHECK(a.json["skipped"]["plan_from_cache"] == false);
  CHECK(b.json["skipped"]["plan_from_cache"] == true);
  // The second scan neither homes nor calibrates again (both still valid).
  CHECK(b.json["skipped"]["homing_runs"] == 0);
  CHECK(b.json["skipped"]["calibrations"] == 0);
  CHECK(b.json["times"]["dark_frames_s"] == 0);
  // report.json says where the computing time went, stage by stage, as written to the file.
  const nlohmann::json read_back = brdf::read_json_input(test::scratch_path("gantry-job", "cache-a") / "report.json", "report");
  CHECK(read_back["compute_s"] == a.json["compute_s"]);
  const nlohmann::json& ca = a.json["compute_s"];
  for (const char* stage : {"plan.directions", "plan.tour", "measure", "reconstruct", "write.reconstruction_binary", "truth.errors"}) {
    CAPTURE(stage);
    REQUIRE(ca.contains(stage));
    CHECK(ca[stage].get<double>() >= 0);
  }
  // The second scan's plan came from the cache: no planning stage ran.
  for (const auto& [stage, seconds] : b.json["compute_s"].items()) CHECK(stage.rfind("plan.", 0) != 0);
  CHECK(b.json["compute_s"].contains("measure"));
}

TEST_CASE("scan job: bad requests are refused before anything moves or is written", "[job]") {
  auto s = session();
  std::vector<double> before;
  for (auto& a : s->devices().axes) {
    REQUIRE(a->connect());
    before.push_back(a->state()->position);
  }
  const double t0 = s->devices().clock->now_s();
  auto r = request(5);
  r.samples = 0;
  const fs::path bad = job_scratch("bad"), bad2 = job_scratch("bad2");
  CHECK_THROWS_WITH(run_until(*s, r, bad, -1, d::StopKind::none), Contains("samples: 0 outside [1, 200]"));
  r = request(5);
  r.material = "analytic:x";
  CHECK_THROWS_WITH(run_until(*s, r, bad2, -1, d::StopKind::none), Contains("material \"analytic:x\""));
  for (std::size_t i = 0; i < before.size(); ++i) {
    const auto st = s->devices().axes[i]->state();
    REQUIRE(st);
    CHECK(st->position == before[i]);  // no axis moved
    CHECK(!st->homed);                 // nor homed
  }
  CHECK(s->devices().clock->now_s() == t0);  // no gantry time passed: nothing waited on a device
  CHECK(fs::is_empty(bad));
  CHECK(fs::is_empty(bad2));
}

TEST_CASE("scan job: raw frames are kept when asked, as 16-bit PGM", "[job]") {
  auto s = session();
  auto r = request(3);
  r.raw_frames = true;
  const fs::path f = job_scratch("frames");
  REQUIRE(run_until(*s, r, f, -1, d::StopKind::none).status == d::ScanState::complete);
  int samples = 0, tiles = 0;
  for (const auto& e : fs::directory_iterator(f / "frames")) {
    const std::string n = e.path().filename().string();
    samples += n.rfind("sample-", 0) == 0;
    tiles += n.rfind("tile-", 0) == 0;
    std::ifstream in(e.path(), std::ios::binary);
    std::string magic, w, h, max;
    in >> magic >> w >> h >> max;
    CHECK(magic == "P5");
    CHECK(max == "65535");
    CHECK(fs::file_size(e.path()) > 2 * std::stoul(w) * std::stoul(h));
  }
  CHECK(samples >= 3);
  CHECK(tiles >= 1);
}

TEST_CASE("scan job: a sample that disagrees with the rest is measured once more, and its second value used", "[job]") {
  // A flash of stray light (the simulated light's "flash" fault: one sample 100x too bright) at each of
  // a range of light checks until one lands on a sample the outlier check can tell from a glossier
  // material; at a peak direction 100x is not told apart, so not every position is expected to be.
  // A matte sample, so that a 100x flash is still measurable at the shortest exposure (one that is
  // not is measured once more at once, which the flash does not outlast).
  auto r = request(20);
  r.material = "sample:grey-felt";
  auto clean_session = session();
  const d::ScanReport clean = run_until(*clean_session, r, job_scratch("flash-clean"), -1, d::StopKind::none);
  REQUIRE(clean.status == d::ScanState::complete);
  CHECK(clean.json["outliers"]["remeasured"].empty());
  CHECK(clean.json["outliers"]["rejected"].empty());
  nlohmann::json cfg;
  cfg = test::sim_json();
  bool seen = false;
  for (int at = 24; at <= 44 && !seen; ++at) {
    const fs::path dir = job_scratch("flash-" + std::to_string(at));
    cfg["simulation"]["faults"] = {{{"device", "light"}, {"kind", "flash"}, {"at", at}}};
    std::ofstream(dir / "sim.json") << cfg.dump(1);
    auto s = std::make_unique<d::ScanSession>(dir / "sim.json", GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 1);
    fs::create_directories(dir / "scan");
    const d::ScanReport rep = run_until(*s, r, dir / "scan", -1, d::StopKind::none);
    INFO("flash at light check " << at << ": " << rep.json.value("error", nlohmann::json()).dump());
    REQUIRE(rep.status == d::ScanState::complete);
    if (rep.json["outliers"]["remeasured"].empty()) continue;
    seen = true;
    INFO("flash at light check " << at);
    REQUIRE(rep.json["outliers"]["remeasured"].size() == 1);
    const int index = rep.json["outliers"]["remeasured"][0].get<int>();
    CHECK(test::line_count(dir / "scan" / "journal.jsonl") == 21);  // 20 samples, one measured once more
    for (const auto& smp : rep.json["samples"]) {
      if (smp["index"].get<int>() != index) {
        CHECK(smp["attempt"] == 1);
        continue;
      }
      CHECK(smp["attempt"] == 2);
      REQUIRE(smp.contains("first_rgb"));
      CHECK(smp["first_rgb"][1].get<double>() > 30 * smp["rgb"][1].get<double>());
    }
    CHECK(rep.json["outliers"]["rejected"].empty());  // its second value agrees
    CHECK(*rep.mapped_rmse < *clean.mapped_rmse * 1.3 + 0.02);
  }
  CHECK(seen);
}

TEST_CASE("scan job: planning and preparing report their steps and the time they leave, the warm-up included", "[job][progress]") {
  const fs::path f = job_scratch("honest-time");
  auto s = session();
  d::JobControl c;
  std::vector<d::ScanProgress> seen;
  d::ScanJobOptions o;
  o.scan_id.assign("job-h");
  o.folder = f;
  o.on_progress = [&](const d::ScanProgress& p) { seen.push_back(p); };
  d::ScanRequest r = request(6);
  r.restarts = 6;
  const auto rep = d::run_scan_job(*s, r, c, o);
  REQUIRE(rep.status == d::ScanState::complete);
  const double warmup_s = rep.json["times"]["warmup_s"].get<double>();
  const double total_s = rep.json["times"]["total_s"].get<double>();
  REQUIRE(warmup_s > 0);

  // Planning: the sample count from the start, the optimiser's restarts each with its time left.
  REQUIRE(!seen.empty());
  CHECK(seen.front().stage == "planning");
  CHECK(seen.front().total == 6);
  std::vector<double> restarts_left;
  for (const auto& p : seen)
    if (p.stage == "planning" && p.step == "optimising directions" && p.step_left_s) restarts_left.push_back(*p.step_left_s);
  CHECK(restarts_left.size() == 6);
  CHECK((!restarts_left.empty() && restarts_left.back() == 0));
  // Preparing: homing, dark frames, then the warm-up counting down; the time left is the whole scan's.
  std::vector<std::string> steps;
  std::vector<double> warmup_left;
  const d::ScanProgress* first = nullptr;
  for (const auto& p : seen) {
    if (p.stage != "preparing" || p.step.empty()) continue;
    if (!first) first = &p;
    if (steps.empty() || steps.back() != p.step) steps.push_back(p.step);
    if (p.step == "lamp warm-up") warmup_left.push_back(*p.step_left_s);
  }
  CHECK(steps == std::vector<std::string>{"homing", "dark frames", "lamp warm-up"});
  REQUIRE(warmup_left.size() >= 2);
  CHECK(warmup_left.front() == Approx(warmup_s));
  CHECK(std::is_sorted(warmup_left.rbegin(), warmup_left.rend()));
  REQUIRE(first);
  // Homing, dark frames, warm-up, calibration and the poses: within 10 % of what the scan took.
  CHECK(first->left_s > warmup_s);
  CHECK(first->left_s == Approx(total_s).epsilon(0.10));
  for (const auto& p : seen)
    if (p.stage == "measuring") CHECK(p.step.empty());
}

TEST_CASE("scan job: an abort during the lamp's warm-up ends the scan within one step of it", "[job][progress]") {
  const fs::path f = job_scratch("warmup-abort");
  auto s = session();
  d::JobControl c;
  int warmup_events = 0;
  d::ScanJobOptions o;
  o.scan_id.assign("job-w");
  o.folder = f;
  o.on_progress = [&](const d::ScanProgress& p) {
    if (p.step == "lamp warm-up" && ++warmup_events == 3) c.stop(d::StopKind::abort);
  };
  const auto rep = d::run_scan_job(*s, request(4), c, o);
  CHECK(rep.status == d::ScanState::aborted);
  CHECK(warmup_events == 3);
  CHECK_THAT(rep.json.dump(), Contains("stopped during the lamp's warm-up"));
}
