#include "gantryd/formats/budget_table.h"

#include <limits>

#include "base/error.h"
#include "base/input_file.h"
#include "base/request_fields.h"

namespace gantry::daemon {
namespace {

using brdf::FieldError;

const nlohmann::json& member(const nlohmann::json& j, const std::string& field, const char* key) {
  if (!j.contains(key)) throw FieldError(field + key, "missing");
  return j[key];
}

double real(const nlohmann::json& j, const std::string& at, const char* key, double hi) {
  return brdf::field_real(member(j, at, key), at + key, 0, hi);
}

BudgetRow row(const nlohmann::json& r, const std::string& at, int n) {
  if (!r.is_object()) throw FieldError(at.substr(0, at.size() - 1), brdf::json_excerpt(r) + " is not an object");
  BudgetRow b;
  b.n = static_cast<int>(brdf::field_integer(member(r, at, "n"), at + "n", n, n));
  b.planned_time_s = real(r, at, "planned_time_s", 1e9);
  b.expected_mapped_rmse = real(r, at, "expected_mapped_rmse", 1e6);
  b.expected_mapped_rmse_se = real(r, at, "expected_mapped_rmse_se", 1e6);
  b.worst_mapped_rmse = real(r, at, "worst_mapped_rmse", 1e6);
  const nlohmann::json& k = member(r, at, "condition_number");
  b.condition_number = k.is_null() ? std::numeric_limits<double>::infinity() : brdf::field_real(k, at + "condition_number", 0, 1e300);
  b.unreachable = static_cast<int>(brdf::field_integer(member(r, at, "unreachable"), at + "unreachable", 0, 1000));
  return b;
}

}  // namespace

BudgetTable budget_table_from_json(const nlohmann::json& j, const std::string& where) {
  try {
    if (!j.is_object()) throw FieldError("(file)", "not a JSON object");
    BudgetTable t;
    t.settings.restarts = static_cast<int>(brdf::field_integer(member(j, "", "restarts"), "restarts", 1, 100000));
    t.settings.seed = brdf::field_seed(member(j, "", "seed"), "seed");
    const nlohmann::json& m = member(j, "", "materials");
    if (!m.is_object()) throw FieldError("materials", brdf::json_excerpt(m) + " is not an object");
    t.settings.materials = static_cast<int>(brdf::field_integer(member(m, "materials/", "count"), "materials/count", 1, 10000));
    const std::string count = std::to_string(t.settings.materials);
    if (m.contains("folder")) {
      const std::string folder = brdf::field_text(m["folder"], "materials/folder");
      brdf::check_text("materials/folder", folder, 4096, false);
      t.settings.over = count + " materials of " + folder;
    } else {
      t.settings.over = count + " analytic materials";
      if (m.contains("first")) {
        const std::string first = brdf::field_text(m["first"], "materials/first");
        brdf::check_text("materials/first", first, 64, false);
        t.settings.over += " (" + first + "..)";
      }
    }
    const nlohmann::json& rows = member(j, "", "rows");
    if (!rows.is_array() || rows.empty() || rows.size() > 200)
      throw FieldError("rows", "not an array of 1 to 200 rows");
    for (std::size_t i = 0; i < rows.size(); ++i)
      t.rows.push_back(row(rows[i], "rows/" + std::to_string(i) + "/", static_cast<int>(i) + 1));
    return t;
  } catch (const FieldError& e) {
    throw brdf::InputError(where + ": " + e.what());
  }
}

}  // namespace gantry::daemon
