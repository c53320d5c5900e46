#include "base/config_node.h"

#include "base/input_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace gantry {
namespace {

std::string escape_token(const std::string& key) {
  std::string s;
  for (char c : key) {
    if (c == '~') s += "~0";
    else if (c == '/') s += "~1";
    else s += c;
  }
  return s;
}

std::string show(const nlohmann::json& v) { return brdf::json_excerpt(v); }

std::string show_number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

std::string ConfigNode::path_of(const std::string& key) const { return pointer_ + "/" + escape_token(key); }

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  std::string where = key.empty() ? (pointer_.empty() ? "/" : pointer_) : path_of(key);
  std::string value;
  if (key.empty()) value = " = " + show(*j_);
  else if (has(key)) value = " = " + show((*j_)[key]);
  throw ConfigError(file_ + ": " + where + value + ": " + message);
}

const nlohmann::json& ConfigNode::member(const std::string& key) const {
  if (!j_->is_object()) fail("", "must be an object");
  auto it = j_->find(key);
  if (it == j_->end()) throw ConfigError(file_ + ": " + path_of(key) + ": missing");
  return *it;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  const auto& m = member(key);
  if (!m.is_object() && !m.is_array()) fail(key, "must be an object or an array");
  return ConfigNode(m, file_, path_of(key));
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::size_t ConfigNode::size() const {
  if (!j_->is_array()) fail("", "must be an array");
  return j_->size();
}

ConfigNode ConfigNode::at(std::size_t index) const {
  if (index >= size()) throw ConfigError(file_ + ": " + pointer_ + "/" + std::to_string(index) + ": missing");
  return ConfigNode((*j_)[index], file_, pointer_ + "/" + std::to_string(index));
}

double ConfigNode::number(const std::string& key) const {
  const auto& m = member(key);
  if (!m.is_number()) fail(key, "must be a number");
  const double v = m.get<double>();
  if (!std::isfinite(v)) fail(key, "must be finite");
  return v;
}

double ConfigNode::number(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

double ConfigNode::range(const std::string& key, double lo, double hi) const {
  const double v = number(key);
  if (!(v >= lo && v <= hi)) fail(key, "must lie within [" + show_number(lo) + ", " + show_number(hi) + "]");
  return v;
}

double ConfigNode::range(const std::string& key, double fallback, double lo, double hi) const {
  return has(key) ? range(key, lo, hi) : fallback;
}

long ConfigNode::integer(const std::string& key, long lo, long hi) const {
  const double v = number(key);
  if (v != std::floor(v)) fail(key, "must be a whole number");
  if (v < lo || v > hi) fail(key, "must lie within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<long>(v);
}

long ConfigNode::integer(const std::string& key, long fallback, long lo, long hi) const {
  return has(key) ? integer(key, lo, hi) : fallback;
}

std::string ConfigNode::string(const std::string& key) const {
  const auto& m = member(key);
  if (!m.is_string()) fail(key, "must be a string");
  return m.get<std::string>();
}

std::string ConfigNode::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

bool ConfigNode::boolean(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const auto& m = member(key);
  if (!m.is_boolean()) fail(key, "must be true or false");
  return m.get<bool>();
}

std::vector<double> ConfigNode::numbers(const std::string& key, std::size_t count) const {
  const auto& m = member(key);
  const std::string shape = "must be an array of " + std::to_string(count) + " finite numbers";
  if (!m.is_array() || m.size() != count) fail(key, shape);
  std::vector<double> v;
  for (const auto& e : m) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) fail(key, shape);
    v.push_back(e.get<double>());
  }
  return v;
}

double ConfigNode::above(const std::string& key, double v, double bound) const {
  if (!(v > bound)) fail(key, "must be above " + show_number(bound));
  return v;
}
double ConfigNode::at_least(const std::string& key, double v, double bound) const {
  if (!(v >= bound)) fail(key, "must be at least " + show_number(bound));
  return v;
}
double ConfigNode::at_most(const std::string& key, double v, double bound) const {
  if (!(v <= bound)) fail(key, "must be at most " + show_number(bound));
  return v;
}

std::string ConfigNode::one_of(const std::string& key, const std::string& v, const std::vector<std::string>& allowed) const {
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "must be one of: " + list);
}

void ConfigNode::only_keys(const std::vector<std::string>& known) const {
  if (!j_->is_object()) fail("", "must be an object");
  for (const auto& [k, v] : j_->items()) {
    bool ok = false;
    for (const auto& n : known) ok = ok || n == k;
    if (!ok) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw ConfigError(file_ + ": " + path_of(k) + ": unknown key (known here: " + list + ")");
    }
  }
}

nlohmann::json read_json_file(const std::string& path) {
  try {
    return brdf::read_json_input(path, "JSON file");
  } catch (const brdf::InputError& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace gantry
