#pragma once
// The scan history in SQLite (DATA/history.sqlite): one row per scan, written when it is queued and
// updated as it runs and ends. Thread-safe (one connection behind a mutex); every statement prepared,
// never a request's text spliced into SQL. Times are UTC ISO 8601 ("2026-12-15T20:10:00Z"), which
// sort as text.
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/utc_time.h"
#include "gantryd/formats/scan_state.h"

struct sqlite3;

namespace gantry::daemon {

struct HistoryRecord {
  std::string id, operator_name, name, material;
  int n = 0, samples_done = 0;
  std::string queued_at, started_at, ended_at;  // empty until then
  ScanState status = ScanState::queued;         // never paused
  std::string model_checksum, config_hash;
  std::optional<double> mapped_rmse, mapped_rmse_noise_free, scan_time_s;
  std::string error;
  std::string qc_verdict;                       // QC jobs: pass | fail | undecided; empty otherwise
  std::string qc_figures;                       // QC jobs: JSON {reference, samples_used, criteria: {name: value}}
};
nlohmann::json to_json(const HistoryRecord& r);

struct HistoryQuery {
  std::optional<std::string> name;    // exact sample name
  std::optional<ScanState> status;
  std::optional<std::string> since;   // queued at or after (YYYY-MM-DD or a full timestamp)
  std::optional<std::string> until;   // queued before
  std::optional<std::string> qc_verdict;
  int limit = 100;                    // [1, 10000], newest first
};

// A name given to a complete scan, for QC jobs to take as their reference (`--reference golden-blue`).
struct ReferenceName {
  std::string name, scan, named_at;
};

class History {
 public:
  // Opens or creates the database; runtime_error naming the file when it cannot.
  explicit History(const std::filesystem::path& file);
  ~History();
  History(const History&) = delete;
  History& operator=(const History&) = delete;

  void put(const HistoryRecord& r);  // insert or replace by id
  std::optional<HistoryRecord> get(const std::string& id);
  std::vector<HistoryRecord> query(const HistoryQuery& q);
  std::vector<HistoryRecord> with_status(const std::vector<ScanState>& statuses);
  // Reference names: false when the name is taken (name_reference) or unknown (remove_reference).
  bool name_reference(const ReferenceName& r);
  bool remove_reference(const std::string& name);
  std::optional<ReferenceName> reference(const std::string& name);
  std::vector<ReferenceName> references();  // by name

 private:
  std::mutex m_;
  sqlite3* db_ = nullptr;
  std::filesystem::path file_;
};

// The current time as the history writes it.
using brdf::utc_now_iso;
// Whether `s` is YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ and a real date and time (a date a query may take).
bool valid_iso_time(const std::string& s);

}  // namespace gantry::daemon
