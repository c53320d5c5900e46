#include "gantryd/service/history.h"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <regex>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

namespace gantry::daemon {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS scans (
  id TEXT PRIMARY KEY,
  operator TEXT NOT NULL DEFAULT '',
  name TEXT NOT NULL,
  material TEXT NOT NULL DEFAULT '',
  n INTEGER NOT NULL,
  samples_done INTEGER NOT NULL DEFAULT 0,
  queued_at TEXT NOT NULL,
  started_at TEXT NOT NULL DEFAULT '',
  ended_at TEXT NOT NULL DEFAULT '',
  status TEXT NOT NULL,
  model_checksum TEXT NOT NULL DEFAULT '',
  config_hash TEXT NOT NULL DEFAULT '',
  mapped_rmse REAL,
  mapped_rmse_noise_free REAL,
  scan_time_s REAL,
  error TEXT NOT NULL DEFAULT '',
  qc_verdict TEXT NOT NULL DEFAULT '',
  qc_figures TEXT NOT NULL DEFAULT ''
);
CREATE INDEX IF NOT EXISTS scans_name ON scans(name);
CREATE INDEX IF NOT EXISTS scans_queued ON scans(queued_at);
CREATE INDEX IF NOT EXISTS scans_status ON scans(status);
CREATE TABLE IF NOT EXISTS reference_names (
  name TEXT PRIMARY KEY,
  scan TEXT NOT NULL,
  named_at TEXT NOT NULL
);
)sql";

// The columns of `scans` and the record's member each holds, in one order for every statement.
using Field = std::variant<std::string HistoryRecord::*, int HistoryRecord::*, std::optional<double> HistoryRecord::*,
                           ScanState HistoryRecord::*>;
struct Column {
  const char* name;
  Field field;
};
const Column kTable[] = {
    {"id", &HistoryRecord::id},
    {"operator", &HistoryRecord::operator_name},
    {"name", &HistoryRecord::name},
    {"material", &HistoryRecord::material},
    {"n", &HistoryRecord::n},
    {"samples_done", &HistoryRecord::samples_done},
    {"queued_at", &HistoryRecord::queued_at},
    {"started_at", &HistoryRecord::started_at},
    {"ended_at", &HistoryRecord::ended_at},
    {"status", &HistoryRecord::status},
    {"model_checksum", &HistoryRecord::model_checksum},
    {"config_hash", &HistoryRecord::config_hash},
    {"mapped_rmse", &HistoryRecord::mapped_rmse},
    {"mapped_rmse_noise_free", &HistoryRecord::mapped_rmse_noise_free},
    {"scan_time_s", &HistoryRecord::scan_time_s},
    {"error", &HistoryRecord::error},
    {"qc_verdict", &HistoryRecord::qc_verdict},
    {"qc_figures", &HistoryRecord::qc_figures},
};

// "id, operator, ..." (separator ", ") or "?,?,..." (separator ",").
std::string column_list(bool placeholders) {
  std::string out;
  for (const Column& c : kTable) {
    if (!out.empty()) out.append(placeholders ? "," : ", ");
    out.append(placeholders ? "?" : c.name);
  }
  return out;
}
const std::string kColumns = column_list(false);

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::filesystem::path& file) : db_(db), file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK) fail("prepare");
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  void text(int i, const std::string& v) {
    if (sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK) fail("bind");
  }
  void integer(int i, long long v) {
    if (sqlite3_bind_int64(s_, i, v) != SQLITE_OK) fail("bind");
  }
  void real(int i, const std::optional<double>& v) {
    const int rc = v ? sqlite3_bind_double(s_, i, *v) : sqlite3_bind_null(s_, i);
    if (rc != SQLITE_OK) fail("bind");
  }
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("step");
  }
  std::string col_text(int i) const {
    const auto* p = sqlite3_column_text(s_, i);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s_, i))) : std::string();
  }
  long long col_int(int i) const { return sqlite3_column_int64(s_, i); }
  std::optional<double> col_real(int i) const {
    if (sqlite3_column_type(s_, i) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(s_, i);
  }

 private:
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(file_.string() + ": history " + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  std::filesystem::path file_;
};

template <class T>
using Value = std::remove_cvref_t<decltype(std::declval<HistoryRecord>().*std::declval<T>())>;

HistoryRecord row(const Statement& s) {
  HistoryRecord r;
  std::string status;
  for (int i = 0; i < static_cast<int>(std::size(kTable)); ++i)
    std::visit(
        [&](auto m) {
          using T = Value<decltype(m)>;
          if constexpr (std::is_same_v<T, std::string>) r.*m = s.col_text(i);
          else if constexpr (std::is_same_v<T, int>) r.*m = static_cast<int>(s.col_int(i));
          else if constexpr (std::is_same_v<T, std::optional<double>>) r.*m = s.col_real(i);
          else status = s.col_text(i);
        },
        kTable[i].field);
  if (const auto st = state_from_name(status); st && *st != ScanState::paused) {
    r.status = *st;
  } else {  // an edited database: reported, never passed on as a state
    r.status = ScanState::failed;
    r.error = "the history database holds the status \"" + status.substr(0, 32) + "\", which is no scan state (" +
              state_names() + ")";
  }
  return r;
}

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
nlohmann::json opt(const std::string& v) { return v.empty() ? nlohmann::json(nullptr) : nlohmann::json(v); }

// The QC figures as stored; a value the database holds that is not JSON (an edited file) is reported
// as such rather than passed on: a discarded value would serialise as "<discarded>", not as JSON.
nlohmann::json stored_qc(const std::string& text) {
  if (text.empty()) return nullptr;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return {{"error", "the history database holds QC figures that are not JSON"}};
  return j;
}

}  // namespace

nlohmann::json to_json(const HistoryRecord& r) {
  return {{"scan", r.id},
          {"operator", r.operator_name},
          {"name", r.name},
          {"material", r.material},
          {"n", r.n},
          {"samples_done", r.samples_done},
          {"queued_at", r.queued_at},
          {"started_at", opt(r.started_at)},
          {"ended_at", opt(r.ended_at)},
          {"status", state_name(r.status)},
          {"model_checksum", r.model_checksum},
          {"config_hash", r.config_hash},
          {"mapped_rmse", opt(r.mapped_rmse)},
          {"mapped_rmse_noise_free", opt(r.mapped_rmse_noise_free)},
          {"scan_time_s", opt(r.scan_time_s)},
          {"error", opt(r.error)},
          {"qc_verdict", opt(r.qc_verdict)},
          {"qc", stored_qc(r.qc_figures)}};
}

History::History(const std::filesystem::path& file) : file_(file) {
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error(file.string() + ": cannot open the history: " + why);
  }
  sqlite3_busy_timeout(db_, 5000);
  char* err = nullptr;
  const std::string setup = std::string("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;") + kSchema;
  if (sqlite3_exec(db_, setup.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "?";
    sqlite3_free(err);
    sqlite3_close(db_);
    throw std::runtime_error(file.string() + ": cannot set up the history: " + why);
  }
  // A history from before QC figures were kept gains their column.
  if (sqlite3_exec(db_, "ALTER TABLE scans ADD COLUMN qc_figures TEXT NOT NULL DEFAULT ''", nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "?";
    sqlite3_free(err);
    if (why.find("duplicate column") == std::string::npos) {
      sqlite3_close(db_);
      throw std::runtime_error(file.string() + ": cannot add the qc_figures column to the history: " + why);
    }
  }
}

History::~History() { sqlite3_close(db_); }

void History::put(const HistoryRecord& r) {
  std::lock_guard lock(m_);
  Statement s(db_, "INSERT OR REPLACE INTO scans (" + kColumns + ") VALUES (" + column_list(true) + ")", file_);
  for (int i = 0; i < static_cast<int>(std::size(kTable)); ++i)
    std::visit(
        [&](auto m) {
          using T = Value<decltype(m)>;
          if constexpr (std::is_same_v<T, std::string>) s.text(i + 1, r.*m);
          else if constexpr (std::is_same_v<T, int>) s.integer(i + 1, r.*m);
          else if constexpr (std::is_same_v<T, std::optional<double>>) s.real(i + 1, r.*m);
          else s.text(i + 1, state_name(r.*m));
        },
        kTable[i].field);
  s.step();
}

std::optional<HistoryRecord> History::get(const std::string& id) {
  std::lock_guard lock(m_);
  Statement s(db_, "SELECT " + kColumns + " FROM scans WHERE id = ?", file_);
  s.text(1, id);
  if (!s.step()) return std::nullopt;
  return row(s);
}

std::vector<HistoryRecord> History::query(const HistoryQuery& q) {
  std::lock_guard lock(m_);
  std::string sql = "SELECT " + kColumns + " FROM scans WHERE 1";
  std::vector<std::string> args;
  if (q.name) sql += " AND name = ?", args.push_back(*q.name);
  if (q.status) sql += " AND status = ?", args.push_back(state_name(*q.status));
  if (q.since) sql += " AND queued_at >= ?", args.push_back(*q.since);
  if (q.until) sql += " AND queued_at < ?", args.push_back(*q.until);
  if (q.qc_verdict) sql += " AND qc_verdict = ?", args.push_back(*q.qc_verdict);
  sql += " ORDER BY queued_at DESC, id DESC LIMIT ?";
  Statement s(db_, sql, file_);
  int i = 1;
  for (const auto& a : args) s.text(i++, a);
  s.integer(i, q.limit);
  std::vector<HistoryRecord> out;
  while (s.step()) out.push_back(row(s));
  return out;
}

bool History::name_reference(const ReferenceName& r) {
  std::lock_guard lock(m_);
  Statement s(db_, "INSERT OR IGNORE INTO reference_names (name, scan, named_at) VALUES (?, ?, ?)", file_);
  s.text(1, r.name);
  s.text(2, r.scan);
  s.text(3, r.named_at);
  s.step();
  return sqlite3_changes(db_) == 1;
}

bool History::remove_reference(const std::string& name) {
  std::lock_guard lock(m_);
  Statement s(db_, "DELETE FROM reference_names WHERE name = ?", file_);
  s.text(1, name);
  s.step();
  return sqlite3_changes(db_) == 1;
}

std::optional<ReferenceName> History::reference(const std::string& name) {
  std::lock_guard lock(m_);
  Statement s(db_, "SELECT name, scan, named_at FROM reference_names WHERE name = ?", file_);
  s.text(1, name);
  if (!s.step()) return std::nullopt;
  return ReferenceName{s.col_text(0), s.col_text(1), s.col_text(2)};
}

std::vector<ReferenceName> History::references() {
  std::lock_guard lock(m_);
  Statement s(db_, "SELECT name, scan, named_at FROM reference_names ORDER BY name", file_);
  std::vector<ReferenceName> out;
  while (s.step()) out.push_back({s.col_text(0), s.col_text(1), s.col_text(2)});
  return out;
}

std::vector<HistoryRecord> History::with_status(const std::vector<ScanState>& statuses) {
  std::vector<HistoryRecord> out;
  for (const auto& st : statuses) {
    HistoryQuery q;
    q.status = st;
    q.limit = 10000;
    for (auto& r : query(q)) out.push_back(std::move(r));
  }
  return out;
}

bool valid_iso_time(const std::string& s) {
  static const std::regex re(R"((\d{4})-(\d{2})-(\d{2})(T(\d{2}):(\d{2}):(\d{2})Z)?)");
  std::smatch m;
  if (s.size() > 20 || !std::regex_match(s, m, re)) return false;
  auto num = [&](int i) { return std::stoi(m[i].str()); };
  const int y = num(1), mo = num(2), d = num(3);
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (mo < 1 || mo > 12 || d < 1 || d > kDays[mo - 1] + (mo == 2 && leap ? 1 : 0)) return false;
  return !m[4].matched || (num(5) < 24 && num(6) < 60 && num(7) < 60);
}

}  // namespace gantry::daemon
