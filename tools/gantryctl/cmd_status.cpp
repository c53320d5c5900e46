#include <cstdio>

#include "commands.h"
#include "follow.h"

namespace gantryctl {

cli::Subcommand status_command(Globals& g) {
  return {"status", "The service's state, the running scan and the gantry", [&g](CLI::App&) {
            return [&g] {
              const nlohmann::json s = g.api().get(kApi + "/status");
              if (g.json) {
                print(s);
                return 0;
              }
              std::printf("state: %s\n", text(s, "state").c_str());
              if (s["scan"].is_string())
                std::printf("scan: %s (%s), %s, sample %d of %d\n", text(s, "scan").c_str(), text(s, "name").c_str(),
                            text(s, "stage").c_str(), s.value("samples_done", 0), s.value("samples_total", 0));
              std::printf("queue: %zu scan(s)\n", s.value("queue", nlohmann::json::array()).size());
              if (const auto hold = queue_hold(s)) std::printf("held: %s\n", hold->c_str());
              const auto& gantry = s["gantry"];
              std::printf("gantry: %s%s\n", text(gantry, "name").c_str(), gantry.value("simulated", false) ? " (simulated)" : "");
              for (const auto& a : gantry.value("axes", nlohmann::json::array())) {
                if (a.contains("fault")) std::printf("  %-12s FAULT %s\n", text(a, "name").c_str(), text(a, "fault").c_str());
                else
                  std::printf("  %-12s %10.3f %-3s %s%s%s\n", text(a, "name").c_str(), a.value("position", 0.0), text(a, "unit").c_str(),
                              a.value("homed", false) ? "homed" : "not homed", a.value("moving", false) ? ", moving" : "",
                              a.value("alarm", false) ? (", ALARM " + text(a, "alarm_text")).c_str() : "");
              }
              return 0;
            };
          }};
}

}  // namespace gantryctl
