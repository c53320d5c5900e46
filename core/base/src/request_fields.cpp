#include "base/request_fields.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/input_file.h"

namespace brdf {

void check_text(const std::string& field, const std::string& v, std::size_t max_chars, bool allow_empty) {
  if (v.empty() && !allow_empty) throw FieldError(field, "must not be empty");
  // Characters, not bytes: the text is UTF-8 (JSON), each character one byte that is not 10xxxxxx.
  const auto chars = std::count_if(v.begin(), v.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; });
  if (static_cast<std::size_t>(chars) > max_chars) throw FieldError(field, "longer than " + std::to_string(max_chars) + " characters");
  for (const unsigned char c : v)
    if (c < 0x20 || c == 0x7f) throw FieldError(field, "contains a control character");
}

void check_range(const std::string& field, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    throw FieldError(field, std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

long long field_integer(const nlohmann::json& v, const std::string& field, long long lo, long long hi) {
  long long x = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
      throw FieldError(field, json_excerpt(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    x = static_cast<long long>(u);
  } else if (v.is_number_integer()) {
    x = v.get<long long>();
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9e15) throw FieldError(field, json_excerpt(v) + " is not a whole number");
    x = static_cast<long long>(d);
  } else {
    throw FieldError(field, json_excerpt(v) + " is not a number");
  }
  check_range(field, x, lo, hi);
  return x;
}

std::uint64_t field_seed(const nlohmann::json& v, const std::string& field) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  return static_cast<std::uint64_t>(field_integer(v, field, 0, std::numeric_limits<long long>::max()));
}

std::string field_text(const nlohmann::json& v, const std::string& field) {
  if (!v.is_string()) throw FieldError(field, json_excerpt(v) + " is not a string");
  return v.get<std::string>();
}

bool field_flag(const nlohmann::json& v, const std::string& field) {
  if (!v.is_boolean()) throw FieldError(field, json_excerpt(v) + " is not true or false");
  return v.get<bool>();
}

double field_real(const nlohmann::json& v, const std::string& field, double lo, double hi) {
  if (!v.is_number()) throw FieldError(field, json_excerpt(v) + " is not a number");
  const double d = v.get<double>();
  if (!(d >= lo && d <= hi)) throw FieldError(field, json_excerpt(v) + " outside [" + json_excerpt(lo) + ", " + json_excerpt(hi) + "]");
  return d;
}

void only_fields(const nlohmann::json& j, const std::string& field, const std::vector<std::string>& known, const std::string& hint) {
  if (!j.is_object()) throw FieldError(field.empty() ? "(body)" : field, json_excerpt(j) + " is not a JSON object");
  for (const auto& [k, v] : j.items())
    if (std::find(known.begin(), known.end(), k) == known.end())
      throw FieldError(field.empty() ? k : field + "/" + k.substr(0, 64), "unknown field" + hint);
}

}  // namespace brdf
