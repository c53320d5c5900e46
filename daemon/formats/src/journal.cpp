#include "gantryd/formats/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>

#include "base/error.h"
#include "base/input_file.h"
#include "base/request_fields.h"
#include "base/units.h"
#include "brdf/dirs_file.h"
#include "gantryd/formats/plan_json.h"

namespace gantry::daemon {
namespace {

constexpr std::size_t kMaxBrackets = 64;

using brdf::FieldError;
using brdf::field_flag;
using brdf::field_integer;
using brdf::field_real;

const nlohmann::json& member(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) throw FieldError(key, "missing");
  return j[key];
}

std::array<double, 3> triple(const nlohmann::json& v, const std::string& field, double lo, double hi) {
  if (!v.is_array() || v.size() != 3) throw FieldError(field, brdf::json_excerpt(v) + " is not an array of 3 numbers");
  std::array<double, 3> r{};
  for (int c = 0; c < 3; ++c) r[c] = field_real(v[c], field + "/" + std::to_string(c), lo, hi);
  return r;
}

brdf::HalfDiff direction(const nlohmann::json& v, const std::string& field) {
  if (!v.is_object()) throw FieldError(field, brdf::json_excerpt(v) + " is not an object");
  brdf::HalfDiff d;
  d.theta_h_rad = brdf::deg_to_rad(field_real(member(v, "theta_h_deg"), field + "/theta_h_deg", 0, 90));
  d.theta_d_rad = brdf::deg_to_rad(field_real(member(v, "theta_d_deg"), field + "/theta_d_deg", 0, 90));
  d.phi_d_rad = brdf::deg_to_rad(field_real(member(v, "phi_d_deg"), field + "/phi_d_deg", -360, 360));
  return d;
}

AxisValues axes(const GantryConfig& g, const nlohmann::json& v, const std::string& field) {
  if (!v.is_object() || v.size() != g.axes.size()) throw FieldError(field, "is not an object with one value per configured axis");
  AxisValues a;
  for (const auto& ax : g.axes) {
    if (!v.contains(ax.name)) throw FieldError(field + "/" + ax.name, "missing");
    a.push_back(field_real(v[ax.name], field + "/" + ax.name, -1e6, 1e6));
  }
  return a;
}

// A journal line's fields (FieldError naming the first bad one).
ScanSample sample_fields(const GantryConfig& g, const nlohmann::json& j, int plan_size) {
  if (!j.is_object()) throw FieldError("(line)", brdf::json_excerpt(j) + " is not a JSON object");
  ScanSample s;
  s.index = static_cast<int>(field_integer(member(j, "index"), "index", 0, plan_size - 1));
  s.planned = direction(member(j, "planned_direction"), "planned_direction");
  s.measured = direction(member(j, "measured_direction"), "measured_direction");
  s.planned_axes = axes(g, member(j, "axes"), "axes");
  s.read_back = axes(g, member(j, "axes_read_back"), "axes_read_back");
  s.swapped = field_flag(member(j, "swapped"), "swapped");
  // As the measurement makes them (measurement.cpp: f clamped at 0), within the samples file's bound.
  s.value.f = triple(member(j, "rgb"), "rgb", 0, brdf::kMaxBrdf);
  s.value.sigma = triple(member(j, "sigma"), "sigma", 0, brdf::kMaxBrdf);
  const auto& px = member(j, "roi_pixels");
  if (!px.is_array() || px.size() != 3) throw FieldError("roi_pixels", brdf::json_excerpt(px) + " is not an array of 3 integers");
  for (int c = 0; c < 3; ++c) s.signal.pixels[c] = static_cast<int>(field_integer(px[c], "roi_pixels/" + std::to_string(c), 0, 1 << 30));
  const auto& ex = member(j, "exposures_us");
  if (!ex.is_array() || ex.empty() || ex.size() > kMaxBrackets)
    throw FieldError("exposures_us", "is not an array of 1 to " + std::to_string(kMaxBrackets) + " exposures");
  for (std::size_t b = 0; b < ex.size(); ++b)
    s.signal.exposures_us.push_back(field_real(ex[b], "exposures_us/" + std::to_string(b), 1e-3, 1e10));
  s.signal.exposure_time_s = field_real(member(j, "exposure_time_s"), "exposure_time_s", 0, 1e7);
  s.signal.underexposed = field_flag(member(j, "underexposed"), "underexposed");
  s.signal.saturated_excluded = static_cast<int>(field_integer(member(j, "saturated_pixels_excluded"), "saturated_pixels_excluded", 0, 1 << 30));
  s.move_time_s = field_real(member(j, "move_time_s"), "move_time_s", 0, 1e7);
  if (j.contains("attempt")) s.attempt = static_cast<int>(field_integer(j["attempt"], "attempt", 1, 2));  // older journals: 1
  return s;
}

}  // namespace

nlohmann::json sample_json(const GantryConfig& g, const ScanSample& s) {
  return {{"index", s.index},
          {"planned_direction", direction_json(s.planned)},
          {"measured_direction", direction_json(s.measured)},
          {"axes", axes_json(g, s.planned_axes)},
          {"axes_read_back", axes_json(g, s.read_back)},
          {"swapped", s.swapped},
          {"rgb", s.value.f},
          {"sigma", s.value.sigma},
          {"roi_pixels", s.signal.pixels},
          {"exposures_us", s.signal.exposures_us},
          {"exposure_time_s", s.signal.exposure_time_s},
          {"underexposed", s.signal.underexposed},
          {"saturated_pixels_excluded", s.signal.saturated_excluded},
          {"move_time_s", s.move_time_s},
          {"attempt", s.attempt}};
}

ScanSample sample_from_json(const GantryConfig& g, const nlohmann::json& j, int plan_size, const std::string& where) {
  try {
    return sample_fields(g, j, plan_size);
  } catch (const FieldError& e) {
    throw brdf::InputError(where + ": " + e.what());
  }
}

JournalWriter::JournalWriter(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot open the journal: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(path.string() + ": the journal is not a regular file");
  }
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::append(const nlohmann::json& line) {
  std::string text = line.dump();
  text += '\n';
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(path_.string() + ": journal write failed: " + std::strerror(n < 0 ? errno : ENOSPC));
    off += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) throw std::runtime_error(path_.string() + ": journal fdatasync failed: " + std::strerror(errno));
}

JournalContents parse_journal(const std::string& text, const GantryConfig& g, int plan_size, const std::string& where) {
  JournalContents out;
  std::set<std::pair<int, int>> seen;  // (index, attempt)
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    const std::size_t nl = text.find('\n', pos);
    const std::string at = where + " line " + std::to_string(line_no);
    if (nl == std::string::npos) {
      out.torn = at + ": " + std::to_string(text.size() - pos) + " bytes without a newline (cut short): dropped";
      break;
    }
    const std::string line = text.substr(pos, nl - pos);
    ScanSample s = sample_from_json(g, brdf::parse_json_input(line, at, 8), plan_size, at);
    if (!seen.insert({s.index, s.attempt}).second)
      throw brdf::InputError(at + ": index: " + std::to_string(s.index) + " journaled twice" +
                             (s.attempt == 2 ? " as measured once more" : ""));
    if (s.attempt == 2 && !seen.count({s.index, 1}))
      throw brdf::InputError(at + ": attempt: 2 for index " + std::to_string(s.index) + ", which was not measured a first time before");
    out.samples.push_back(std::move(s));
    pos = nl + 1;
    out.valid_bytes = pos;
  }
  return out;
}

JournalContents read_journal(const std::filesystem::path& path, const GantryConfig& g, int plan_size) {
  return parse_journal(brdf::read_input_file(path, kMaxJournalBytes, "journal"), g, plan_size, path.string());
}

}  // namespace gantry::daemon
