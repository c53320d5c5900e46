#pragma once
// Typed access to a JSON configuration whose errors name the file, the JSON pointer, the value and the
// bound (after Klipper's configfile getters): e.g.
//   config/sim.json: /axes/2/max_velocity = -3: must be above 0
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/error.h"

namespace gantry {

class ConfigError : public brdf::InputError {
 public:
  using brdf::InputError::InputError;
};

class ConfigNode {
 public:
  ConfigNode(const nlohmann::json& j, std::string file, std::string pointer = "")
      : j_(&j), file_(std::move(file)), pointer_(std::move(pointer)) {}

  const std::string& pointer() const { return pointer_; }
  const std::string& file() const { return file_; }
  const nlohmann::json& json() const { return *j_; }
  bool has(const std::string& key) const { return j_->is_object() && j_->contains(key); }

  ConfigNode child(const std::string& key) const;            // required object member
  std::optional<ConfigNode> optional_child(const std::string& key) const;
  ConfigNode at(std::size_t index) const;
  std::size_t size() const;                                  // array length (throws if not an array)

  // Required numbers with bounds; `above` excludes the bound, `min`/`max` include it.
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  // A number within [lo, hi] (physical bounds: a speed above 0 but 5e-324 is no speed).
  double range(const std::string& key, double lo, double hi) const;
  double range(const std::string& key, double fallback, double lo, double hi) const;
  // A whole number within [lo, hi], refused (with the bounds) if fractional or outside.
  long integer(const std::string& key, long lo, long hi) const;
  long integer(const std::string& key, long fallback, long lo, long hi) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::vector<double> numbers(const std::string& key, std::size_t count) const;  // fixed-length array

  // Checks on a value already read, with the member's pointer in the message.
  double above(const std::string& key, double v, double bound) const;
  double at_least(const std::string& key, double v, double bound) const;
  double at_most(const std::string& key, double v, double bound) const;
  std::string one_of(const std::string& key, const std::string& v, const std::vector<std::string>& allowed) const;
  // Throws a ConfigError "FILE: POINTER/KEY = VALUE: MESSAGE".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  // Every member must be one of `known`: a misspelt key is an error, not a silent default.
  void only_keys(const std::vector<std::string>& known) const;

 private:
  const nlohmann::json& member(const std::string& key) const;
  std::string path_of(const std::string& key) const;
  const nlohmann::json* j_;
  std::string file_;
  std::string pointer_;
};

// Reads and parses a JSON file; a syntax error names the file and byte.
nlohmann::json read_json_file(const std::string& path);

}  // namespace gantry
