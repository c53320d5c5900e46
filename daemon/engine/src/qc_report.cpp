#include "gantryd/engine/qc_report.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "base/output_file.h"

namespace gantry::daemon {
namespace {

// The JSON this reads is the job's own report.json content; every access still checks its type, so a
// field missing (an older report) leaves a blank, never a throw.
std::optional<double> number(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}
std::optional<double> element(const nlohmann::json& a, std::size_t i) {
  if (!a.is_array() || i >= a.size() || !a[i].is_number()) return std::nullopt;
  return a[i].get<double>();
}
std::string text(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}
const nlohmann::json& child(const nlohmann::json& j, const char* key) {
  static const nlohmann::json kNull;
  return j.is_object() && j.contains(key) ? j[key] : kNull;
}

std::string fixed(std::optional<double> v, int digits) {
  if (!v || !std::isfinite(*v)) return "";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", digits, *v);
  return b;
}

std::string html(std::string_view s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

// RFC 4180 quoting; a text field a spreadsheet would run as a formula (= + - @ first) gets a leading '.
std::string csv(const std::string& s, bool is_text) {
  std::string v = s;
  if (is_text && !v.empty() && (v[0] == '=' || v[0] == '+' || v[0] == '-' || v[0] == '@' || v[0] == '\t' || v[0] == '\r')) v = "'" + v;
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string q = "\"";
  for (const char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// One line of the table: a colour coordinate, CIEDE2000 or gloss at one angle.
struct Line {
  Line(std::string k, double a, std::string q) : kind(std::move(k)), angle_deg(a), quantity(std::move(q)) {}
  std::string kind;      // colour | gloss
  double angle_deg = 0;  // aspecular angle (colour) or geometry (gloss)
  std::string quantity;  // L*, a*, b*, dE00, GU
  std::optional<double> part, reference, difference, low, high, tolerance, margin;
  std::string state;     // pass | fail | undecided (the criteria only)
};

// The criterion `prefix@ANGLE` of the QC section, or null.
const nlohmann::json* criterion(const nlohmann::json& qc, const std::string& prefix, double angle_deg) {
  for (const auto& c : child(qc, "criteria")) {
    const std::string name = text(c, "name");
    if (name.rfind(prefix + "@", 0) != 0) continue;
    char* end = nullptr;
    const double a = std::strtod(name.c_str() + prefix.size() + 1, &end);
    if (end && *end == '\0' && std::abs(a - angle_deg) < 1e-9) return &c;
  }
  return nullptr;
}

void fill(Line& l, const nlohmann::json* c) {
  if (!c) return;
  l.difference = number(*c, "value");
  l.low = number(*c, "low");
  l.high = number(*c, "high");
  l.tolerance = number(*c, "tolerance");
  l.margin = number(*c, "margin");
  l.state = text(*c, "state");
}

std::vector<Line> lines(const nlohmann::json& qc) {
  std::vector<Line> out;
  const nlohmann::json& part = child(qc, "figures");
  const nlohmann::json& ref = child(qc, "reference_figures");
  const nlohmann::json& angles = child(qc, "aspecular_deg");
  static const char* kCoordinates[3] = {"L*", "a*", "b*"};
  for (std::size_t k = 0; angles.is_array() && k < angles.size(); ++k) {
    const double angle = element(angles, k).value_or(0);
    const nlohmann::json& pl = child(part, "lab").is_array() && k < child(part, "lab").size() ? child(part, "lab")[k] : nlohmann::json();
    const nlohmann::json& rl = child(ref, "lab").is_array() && k < child(ref, "lab").size() ? child(ref, "lab")[k] : nlohmann::json();
    for (std::size_t c = 0; c < 3; ++c) {
      Line l{"colour", angle, kCoordinates[c]};
      l.part = element(pl, c);
      l.reference = element(rl, c);
      if (l.part && l.reference) l.difference = *l.part - *l.reference;
      out.push_back(l);
    }
    Line d{"colour", angle, "dE00"};
    fill(d, criterion(qc, "dE00", angle));
    out.push_back(d);
  }
  const nlohmann::json& gloss = child(qc, "gloss_angles_deg");
  for (std::size_t k = 0; gloss.is_array() && k < gloss.size(); ++k) {
    const double angle = element(gloss, k).value_or(0);
    Line g{"gloss", angle, "GU"};
    g.part = element(child(part, "gloss_gu"), k);
    g.reference = element(child(ref, "gloss_gu"), k);
    fill(g, criterion(qc, "gloss", angle));
    if (!g.difference && g.part && g.reference) g.difference = *g.part - *g.reference;
    out.push_back(g);
  }
  return out;
}

std::string angle_text(double a) { return fixed(a, std::abs(a - std::round(a)) < 1e-9 ? 0 : 1); }

struct Facts {
  std::vector<std::pair<std::string, std::string>> items;
};

Facts facts(const nlohmann::json& report, const std::string& date) {
  const nlohmann::json& qc = child(report, "qc");
  const nlohmann::json& ref = child(qc, "reference");
  Facts f;
  f.items.push_back({"part", text(report, "name")});
  f.items.push_back({"scan", text(report, "scan")});
  std::string reference = text(ref, "name");
  if (reference.empty()) reference = text(ref, "spec");
  if (text(ref, "kind") == "scan") reference += ", " + fixed(number(ref, "samples"), 0) + " samples";
  f.items.push_back({"reference", reference});
  f.items.push_back({"operator", text(report, "operator").empty() ? "not given" : text(report, "operator")});
  f.items.push_back({"date (UTC)", date});
  f.items.push_back({"verdict", text(qc, "verdict")});
  f.items.push_back({"samples used", fixed(number(qc, "samples_used"), 0) + " of " + fixed(number(qc, "samples_planned"), 0) + " planned"});
  f.items.push_back({"why it stopped", qc_stop_reason(qc)});
  const std::string advice = qc_advice(qc);
  if (!advice.empty()) f.items.push_back({"what would decide it", advice});
  const nlohmann::json& u = child(qc, "uncertainty");
  f.items.push_back({"intervals", fixed(number(u, "coverage").value_or(0) * 100, 0) + " % coverage (" + fixed(number(u, "members"), 0) +
                                      " posterior members, model residual " + fixed(number(u, "model_residual"), 3) + ")"});
  return f;
}

std::string html_page(const nlohmann::json& report, const std::string& date) {
  const nlohmann::json& qc = child(report, "qc");
  const std::string verdict = text(qc, "verdict");
  std::string h =
      "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>QC report: " + html(text(report, "name")) +
      "</title>\n<style>body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#1f2328}h1{font-size:20px}"
      "table{border-collapse:collapse;margin:8px 0 20px}th,td{border:1px solid #c8ccd1;padding:3px 8px;text-align:right;white-space:nowrap}"
      "th{background:#f0f2f4}td.t{text-align:left}.pass{color:#1b7f3b;font-weight:700}.fail{color:#b3261e;font-weight:700}"
      ".undecided{color:#a15c00;font-weight:700}.verdict{font-size:22px;padding:4px 14px;border:2px solid}"
      "dl{display:grid;grid-template-columns:max-content 1fr;gap:2px 16px}dt{color:#5f6368}dd{margin:0}</style></head>\n<body>\n";
  h += "<h1>QC report: " + html(text(report, "name")) + "</h1>\n<p><span class=\"verdict " + html(verdict) + "\" id=\"verdict\">" +
       html(verdict) + "</span></p>\n<dl>\n";
  for (const auto& [k, v] : facts(report, date).items) h += "<dt>" + html(k) + "</dt><dd>" + html(v) + "</dd>\n";
  h += "</dl>\n";
  const std::vector<Line> ls = lines(qc);
  h += "<h2>Colour (CIELAB, D65, 10&deg; observer) per aspecular angle</h2>\n<table id=\"colour\"><tr><th>angle [&deg;]</th>"
       "<th>L* part</th><th>a* part</th><th>b* part</th><th>L* reference</th><th>a* reference</th><th>b* reference</th>"
       "<th>dL*</th><th>da*</th><th>db*</th><th>dE00</th><th>interval</th><th>tolerance</th><th>margin</th><th>state</th></tr>\n";
  for (std::size_t i = 0; i + 3 < ls.size() + 0 && ls[i].kind == "colour"; i += 4) {
    const Line &L = ls[i], &a = ls[i + 1], &b = ls[i + 2], &e = ls[i + 3];
    h += "<tr><td>" + angle_text(L.angle_deg) + "</td><td>" + fixed(L.part, 2) + "</td><td>" + fixed(a.part, 2) + "</td><td>" +
         fixed(b.part, 2) + "</td><td>" + fixed(L.reference, 2) + "</td><td>" + fixed(a.reference, 2) + "</td><td>" + fixed(b.reference, 2) +
         "</td><td>" + fixed(L.difference, 2) + "</td><td>" + fixed(a.difference, 2) + "</td><td>" + fixed(b.difference, 2) + "</td><td>" +
         fixed(e.difference, 2) + "</td><td>[" + fixed(e.low, 2) + ", " + fixed(e.high, 2) + "]</td><td>" + fixed(e.tolerance, 2) +
         "</td><td>" + fixed(e.margin, 2) + "</td><td class=\"t " + html(e.state) + "\">" + html(e.state) + "</td></tr>\n";
  }
  h += "</table>\n<h2>Gloss [GU] per geometry</h2>\n<table id=\"gloss\"><tr><th>geometry [&deg;]</th><th>part</th><th>reference</th>"
       "<th>difference</th><th>interval</th><th>tolerance</th><th>margin</th><th>state</th></tr>\n";
  for (const Line& g : ls) {
    if (g.kind != "gloss") continue;
    h += "<tr><td>" + angle_text(g.angle_deg) + "</td><td>" + fixed(g.part, 1) + "</td><td>" + fixed(g.reference, 1) + "</td><td>" +
         fixed(g.difference, 1) + "</td><td>[" + fixed(g.low, 1) + ", " + fixed(g.high, 1) + "]</td><td>" + fixed(g.tolerance, 1) +
         "</td><td>" + fixed(g.margin, 1) + "</td><td class=\"t " + html(g.state) + "\">" + html(g.state) + "</td></tr>\n";
  }
  h += "</table>\n<p>Margin = tolerance - difference (negative: beyond it). Predicted from the part's reconstructed BRDF "
       "(gantryd, docs/qc.md).</p>\n</body></html>\n";
  return h;
}

std::string csv_file(const nlohmann::json& report, const std::string& date) {
  std::string c;
  for (const auto& [k, v] : facts(report, date).items) c += csv(k, true) + "," + csv(v, true) + "\r\n";
  c += "\r\nkind,angle_deg,quantity,part,reference,difference,low,high,tolerance,margin,state\r\n";
  for (const Line& l : lines(child(report, "qc"))) {
    const int d = l.quantity == "GU" ? 2 : 3;
    c += l.kind + "," + angle_text(l.angle_deg) + "," + l.quantity + "," + fixed(l.part, d) + "," + fixed(l.reference, d) + "," +
         fixed(l.difference, d) + "," + fixed(l.low, d) + "," + fixed(l.high, d) + "," + fixed(l.tolerance, d) + "," + fixed(l.margin, d) +
         "," + csv(l.state, true) + "\r\n";
  }
  return c;
}

}  // namespace

std::string qc_stop_reason(const nlohmann::json& qc) {
  const std::string used = fixed(number(qc, "samples_used"), 0), planned = fixed(number(qc, "samples_planned"), 0);
  if (child(qc, "stopped_early").is_boolean() && child(qc, "stopped_early").get<bool>())
    return "stopped early after " + used + " of " + planned + " samples: the verdict held for " + fixed(number(qc, "confirm"), 0) +
           " assessments in a row";
  if (used == planned) return "every planned sample measured (" + planned + ")";
  return used + " of " + planned + " samples assessed";
}

std::string qc_advice(const nlohmann::json& qc) {
  if (text(qc, "verdict") != "undecided") return "";
  std::string open;
  for (const auto& c : child(qc, "criteria")) {
    if (text(c, "state") != "undecided") continue;
    const int d = text(c, "name").rfind("gloss", 0) == 0 ? 1 : 2;
    open += (open.empty() ? "" : "; ") + text(c, "name") + " [" + fixed(number(c, "low"), d) + ", " + fixed(number(c, "high"), d) +
            "] holds its tolerance " + fixed(number(c, "tolerance"), d);
  }
  if (open.empty()) open = "fewer samples than min_samples were assessed";
  std::string a = open + ". More samples narrow the part's interval: run the job again with more samples (it had " +
                  fixed(number(qc, "samples_planned"), 0) + ")";
  const nlohmann::json& ref = child(qc, "reference");
  if (text(ref, "kind") == "scan") a += ", against a reference scanned with more samples (it has " + fixed(number(ref, "samples"), 0) + ")";
  return a + "; or agree a tolerance with the customer that the interval falls on one side of.";
}

QcCoverage qc_interval_coverage(const nlohmann::json& qc) {
  QcCoverage c;
  const nlohmann::json& truth = child(child(qc, "truth"), "criteria");
  for (const auto& t : truth) {
    const std::string name = text(t, "name");
    const auto v = number(t, "value");
    const nlohmann::json* est = nullptr;
    for (const auto& e : child(qc, "criteria"))
      if (text(e, "name") == name) est = &e;
    const auto lo = est ? number(*est, "low") : std::nullopt, hi = est ? number(*est, "high") : std::nullopt;
    if (!v || !lo || !hi) continue;
    const bool in = *lo <= *v && *v <= *hi;
    if (name.rfind("gloss", 0) == 0) {
      ++c.gloss_total;
      c.gloss_covered += in;
    } else {
      ++c.colour_total;
      c.colour_covered += in;
      if (const auto tol = number(*est, "tolerance"); tol && *v <= 2 * *tol) {
        ++c.colour_near_total;
        c.colour_near_covered += in;
      }
    }
  }
  return c;
}

QcCoverage& QcCoverage::operator+=(const QcCoverage& o) {
  colour_covered += o.colour_covered;
  colour_total += o.colour_total;
  gloss_covered += o.gloss_covered;
  gloss_total += o.gloss_total;
  colour_near_covered += o.colour_near_covered;
  colour_near_total += o.colour_near_total;
  return *this;
}

void write_qc_reports(const std::filesystem::path& folder, const nlohmann::json& report, const std::string& date) {
  brdf::write_output_file(folder / "qc-report.html", html_page(report, date), "QC report");
  brdf::write_output_file(folder / "qc-report.csv", csv_file(report, date), "QC report");
}

}  // namespace gantry::daemon
