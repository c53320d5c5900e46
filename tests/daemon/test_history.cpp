// The scan history (gantryd/service/history.h): what is put comes back, and what the database holds is shown
// as valid JSON even when the file was edited.
#include <catch2/catch.hpp>

#include <sqlite3.h>

#include "gantryd/service/history.h"
#include "catch_names.h"
#include "scratch.h"

namespace d = gantry::daemon;

namespace {

d::HistoryRecord record(const std::string& id) {
  d::HistoryRecord r;
  r.id = id;
  r.operator_name = "tech";
  r.name = "part 7";
  r.material = "sample:grey-felt";
  r.n = 20;
  r.samples_done = 20;
  r.queued_at = "2026-12-21T10:00:00Z";
  r.status = d::ScanState::complete;
  r.mapped_rmse = 0.1;
  r.qc_verdict = "pass";
  r.qc_figures = R"({"reference": "sample:grey-felt", "samples_used": 8, "criteria": {"delta_e00": 0.4}})";
  return r;
}

// A history holding record s1, then edited with `sql` as a user with sqlite3 could; opened again.
std::filesystem::path edited_history(const std::string& name, const char* sql) {
  const auto file = test::scratch_folder("history", name) / "history.sqlite";
  {
    d::History h(file);
    h.put(record("s1"));
  }
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open(file.c_str(), &db) == SQLITE_OK);
  REQUIRE(sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK);
  sqlite3_close(db);
  return file;
}

}  // namespace

TEST_CASE("history: a record put comes back, its QC figures as JSON", "[history]") {
  const auto dir = test::scratch_folder("history", "roundtrip");
  d::History h(dir / "history.sqlite");
  h.put(record("s1"));
  const auto r = h.get("s1");
  REQUIRE(r.has_value());
  const nlohmann::json j = d::to_json(*r);
  CHECK(j["qc"]["samples_used"] == 8);
  CHECK(j["mapped_rmse"] == 0.1);
  CHECK(j["started_at"].is_null());
  CHECK_FALSE(h.get("s2").has_value());
}

TEST_CASE("history: QC figures the database holds that are not JSON are reported, not passed on", "[history]") {
  d::History h(edited_history("edited", "UPDATE scans SET qc_figures = '{\"criteria\": ' WHERE id = 's1'"));
  const auto r = h.get("s1");
  REQUIRE(r.has_value());
  const nlohmann::json j = d::to_json(*r);
  CHECK(j["qc"]["error"].get<std::string>().find("not JSON") != std::string::npos);
  CHECK(nlohmann::json::parse(j.dump())["qc"] == j["qc"]);  // the whole record serialises as JSON
}

TEST_CASE("history: a status the database holds that is no scan state is reported, not taken for one", "[history]") {
  d::History h(edited_history("edited-status", "UPDATE scans SET status = 'finished' WHERE id = 's1'"));
  const auto r = h.get("s1");
  REQUIRE(r.has_value());
  CHECK(r->status == d::ScanState::failed);
  CHECK_THAT(r->error, Catch::Matchers::Contains("\"finished\", which is no scan state"));
  d::HistoryQuery q;
  q.status = d::ScanState::complete;
  CHECK(h.query(q).empty());  // not listed as what it is not
}

TEST_CASE("history: a query date must exist", "[history]") {
  for (const char* ok : {"2026-12-22", "2024-02-29", "2026-12-22T23:59:59Z", "2000-02-29"}) CHECK(d::valid_iso_time(ok));
  for (const char* no : {"2026-13-45", "2026-00-10", "2026-04-31", "2023-02-29", "1900-02-29", "2026-12-22T24:00:00Z",
                         "2026-12-22T10:60:00Z", "2026-12-22T10:00:60Z", "2026-1-5", "yesterday", ""})
    CHECK_FALSE(d::valid_iso_time(no));
}
