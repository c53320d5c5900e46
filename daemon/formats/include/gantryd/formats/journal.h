#pragma once
// A scan's journal (journal.jsonl): one JSON object per measured sample, one line each, appended,
// flushed and fsynced before the next move, so that a crash, a power loss or `kill -9` loses nothing
// measured. Each line is the sample as report.json lists it (sample_json).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gantry/config.h"
#include "gantryd/formats/scan_sample.h"

namespace gantry::daemon {

// A sample as journal.jsonl and report.json hold it: directions in degrees with their MERL cell, axes by
// name in axis units, rgb and sigma in 1/sr, exposures in microseconds.
nlohmann::json sample_json(const GantryConfig& g, const ScanSample& s);
// Back from that form; InputError naming `where`, the field, the value and the bound. `plan_size`
// bounds the index.
ScanSample sample_from_json(const GantryConfig& g, const nlohmann::json& j, int plan_size, const std::string& where);

class JournalWriter {
 public:
  // Opens (creating) for appending; runtime_error naming the file when it cannot.
  explicit JournalWriter(const std::filesystem::path& path);
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  // One line, written whole, then fdatasync; runtime_error on any failure (a full disk).
  void append(const nlohmann::json& line);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// A journal longer than this is refused (a 20-sample scan writes a few tens of kB).
inline constexpr std::uint64_t kMaxJournalBytes = 16ull << 20;

struct JournalContents {
  std::vector<ScanSample> samples;   // in the order measured (attempt 2 after attempt 1)
  std::optional<std::string> torn;   // a last line cut short (power lost mid-write): dropped, and why
  std::size_t valid_bytes = 0;       // the length of the whole lines (where an append goes on)
};

// Reads a journal back (resume). Every line must be a sample of this plan; indices unique, except that
// a sample measured once more (attempt 2) follows its first measurement. A last line
// without its newline is the one a crash cut short: dropped and reported. InputError otherwise.
JournalContents parse_journal(const std::string& text, const GantryConfig& g, int plan_size, const std::string& where);
JournalContents read_journal(const std::filesystem::path& path, const GantryConfig& g, int plan_size);

}  // namespace gantry::daemon
