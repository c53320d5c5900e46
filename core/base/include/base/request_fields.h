#pragma once
// The typed reader of request bodies (the HTTP API's scans, a resumed scan's request.json): the
// counterpart of ConfigNode for JSON a client sends, whose errors name the field as the API documents
// it ("qc/min_samples"), the value and the bound: "samples: 0 outside [1, 200]" (docs/api.md).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/error.h"

namespace brdf {

// An InputError about one field of a request (HTTP 400 naming `field`).
class FieldError : public InputError {
 public:
  FieldError(std::string field, const std::string& message) : InputError(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// An integer literal, or a float with an integral value (2.0), within [lo, hi].
long long field_integer(const nlohmann::json& v, const std::string& field, long long lo, long long hi);
// A seed: any unsigned 64-bit integer.
std::uint64_t field_seed(const nlohmann::json& v, const std::string& field);
std::string field_text(const nlohmann::json& v, const std::string& field);
bool field_flag(const nlohmann::json& v, const std::string& field);
double field_real(const nlohmann::json& v, const std::string& field, double lo, double hi);
// `j`, the object at `field` ("" for the request's root, named "(body)"), must hold only the fields
// named in `known`: "FIELD/KEY: unknown field" otherwise (at the root "KEY: ..."), `hint` appended.
void only_fields(const nlohmann::json& j, const std::string& field, const std::vector<std::string>& known,
                 const std::string& hint = "");
// Checks of values already read: text of at most `max_chars` UTF-8 characters without control
// characters (and not empty unless allowed), an integer within [lo, hi].
void check_text(const std::string& field, const std::string& v, std::size_t max_chars, bool allow_empty);
void check_range(const std::string& field, long long v, long long lo, long long hi);

}  // namespace brdf
