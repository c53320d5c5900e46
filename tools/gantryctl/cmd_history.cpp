#include <cstdio>

#include "commands.h"
#include "gantryd/formats/scan_state.h"

namespace gantryctl {

cli::Subcommand history_command(Globals& g) {
  return {"history", "Past scans, newest first", [&g](CLI::App& c) {
            struct Args {
              std::string name, status, since, until, qc_verdict;
              int limit = 20;
            };
            auto a = std::make_shared<Args>();
            c.add_option("--name", a->name, "Only this sample name");
            c.add_option("--status", a->status, std::string("Only this status (one of: ") + gantry::daemon::stored_state_names() + ")");
            c.add_option("--since", a->since, "Queued on or after (YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ)");
            c.add_option("--until", a->until, "Queued before");
            c.add_option("--qc-verdict", a->qc_verdict, "Only QC jobs with this verdict (pass, fail, undecided)");
            c.add_option("--limit", a->limit, "At most this many")->capture_default_str()->check(CLI::Range(1, 10000));
            return [&g, a] {
              if (!a->status.empty() && !gantry::daemon::stored_state_from_name(a->status))
                throw CallError(kRefused, "--status " + a->status + ": not a status history keeps (one of: " +
                                              gantry::daemon::stored_state_names() + ")");
              std::string q = "?limit=" + std::to_string(a->limit);
              for (const auto& [key, value] : {std::pair<const char*, const std::string*>{"name", &a->name}, {"status", &a->status},
                                               {"since", &a->since}, {"until", &a->until}, {"qc_verdict", &a->qc_verdict}})
                if (!value->empty()) q += std::string("&") + key + "=" + url_encode(*value);
              const nlohmann::json h = g.api().get(kApi + "/history" + q);
              if (g.json) {
                print(h);
                return 0;
              }
              std::printf("%-20s %-20s %-12s %7s %-20s %10s %-9s\n", "scan", "name", "status", "samples", "queued", "mapped RMSE", "QC");
              for (const auto& r : h.value("scans", nlohmann::json::array())) {
                // Samples used of planned: a QC job's the verdict used, a scan's measured.
                int used = r.contains("samples_done") && r["samples_done"].is_number_integer() ? r["samples_done"].get<int>() : 0;
                if (r.contains("qc") && r["qc"].is_object() && r["qc"].contains("samples_used") && r["qc"]["samples_used"].is_number_integer())
                  used = r["qc"]["samples_used"].get<int>();
                const int n = r.contains("n") && r["n"].is_number_integer() ? r["n"].get<int>() : 0;
                const std::string samples = std::to_string(used) + "/" + std::to_string(n);
                std::printf("%-20s %-20s %-12s %7s %-20s %10s %-9s\n", text(r, "scan").c_str(), text(r, "name").substr(0, 20).c_str(),
                            text(r, "status").c_str(), samples.c_str(), text(r, "queued_at").c_str(), num(r, "mapped_rmse").c_str(),
                            text(r, "qc_verdict").c_str());
              }
              return 0;
            };
          }};
}

}  // namespace gantryctl
