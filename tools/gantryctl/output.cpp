#include <cstdio>
#include <cstdlib>

#include "commands.h"
#include "follow.h"
#include "gantryd/formats/token_file.h"

namespace gantryctl {

ApiClient& Globals::api() {
  if (!api_) {
    Endpoint ep;
    if (!url.empty()) ep.url = url;
    else if (const char* u = std::getenv("GANTRY_URL"); u && *u) ep.url = u;
    if (token_file.empty())
      if (const char* t = std::getenv("GANTRY_TOKEN_FILE"); t && *t) token_file = t;
    if (!token_file.empty()) ep.token = gantry::daemon::read_token_file(token_file);
    api_ = std::make_unique<ApiClient>(ep);
  }
  return *api_;
}

void print(const nlohmann::json& j) {
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

std::string text(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string("-");
}

std::string num(const nlohmann::json& j, const char* key, const char* fmt) {
  if (!j.contains(key) || !j[key].is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, j[key].get<double>());
  return b;
}

void summary(const nlohmann::json& rec) {
  const bool error = rec.contains("error") && rec["error"].is_string();
  std::printf("scan %s (%s): %s, %d of %d samples, mapped RMSE %s (noise-free %s), scan time %s s%s%s\n", text(rec, "scan").c_str(),
              text(rec, "name").c_str(), text(rec, "state").c_str(), rec.value("samples_done", 0), rec.value("n", 0),
              num(rec, "mapped_rmse").c_str(), num(rec, "mapped_rmse_noise_free").c_str(), num(rec, "scan_time_s", "%.1f").c_str(),
              error ? "; " : "", error ? rec["error"].get<std::string>().c_str() : "");
  if (!rec.contains("report") || !rec["report"].is_object()) return;
  const nlohmann::json& rep = rec["report"];
  // The samples measured again or left out (report.json "outliers"), and what the figures mean.
  if (rep.contains("outliers") && rep["outliers"].is_object()) {
    const nlohmann::json& o = rep["outliers"];
    if (o.contains("remeasured") && o["remeasured"].is_array())
      for (const auto& x : o["remeasured"])
        if (x.is_number_integer()) std::printf("  sample %d measured once more: its first value disagreed with the others\n", x.get<int>());
    if (o.contains("rejected") && o["rejected"].is_array())
      for (const auto& x : o["rejected"])
        if (x.is_object() && x.contains("index") && x["index"].is_number_integer())
          std::printf("  sample %d left out of the reconstruction: it disagrees with the others (robust |z| %s)\n", x["index"].get<int>(),
                      num(x, "score", "%.1f").c_str());
  }
  if (rep.contains("reading") && rep["reading"].is_object()) std::printf("  %s\n", text(rep["reading"], "text").c_str());
}

int finish(Globals& g, const std::string& id, std::uint64_t after_seq) {
  const nlohmann::json rec = wait_for_scan(g.api(), id, after_seq, g.json);
  if (g.json) print(rec);
  else summary(rec);
  return exit_for_status(rec.value("state", std::string()));
}

}  // namespace gantryctl
