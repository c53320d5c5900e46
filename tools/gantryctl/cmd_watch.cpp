#include <cstdio>
#include <optional>
#include <utility>

#include "commands.h"
#include "follow.h"

namespace gantryctl {

cli::Subcommand watch_command(Globals& g) {
  return {"watch", "Follow a running or queued scan to its end (without SCAN: the running one, else the next queued)",
          [&g](CLI::App& c) {
            auto id = std::make_shared<std::string>();
            c.add_option("SCAN", *id, "The scan (default: the running scan, else the first queued)");
            return [&g, id] {
              std::string scan = *id;
              if (scan.empty()) {
                const nlohmann::json s = g.api().get(kApi + "/status");
                if (s.contains("scan") && s["scan"].is_string()) scan = s["scan"].get<std::string>();
                else if (s.contains("queue") && s["queue"].is_array() && !s["queue"].empty() && s["queue"][0].is_string())
                  scan = s["queue"][0].get<std::string>();
                else
                  throw CallError(kConflict, "nothing to watch: no scan is running or queued (`gantryctl history` lists past scans)");
              }
              std::optional<nlohmann::json> first;
              if (!g.json) {
                const nlohmann::json& rec = first.emplace(g.api().get(kApi + "/scans/" + url_encode(scan)));
                std::string where = text(rec, "state");
                if (const auto at = queue_position(rec)) where += ", position " + std::to_string(*at);
                std::printf("watching scan %s (%s): %s\n", scan.c_str(), text(rec, "name").c_str(), where.c_str());
                if (const auto hold = queue_hold(rec)) std::printf("held: %s\n", hold->c_str());
                std::fflush(stdout);
              }
              const nlohmann::json rec = wait_for_scan(g.api(), url_encode(scan), std::nullopt, g.json, kInterrupted, std::move(first));
              if (g.json) print(rec);
              else summary(rec);
              return exit_for_status(rec.value("state", std::string()));
            };
          }};
}

}  // namespace gantryctl
