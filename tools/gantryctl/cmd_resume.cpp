#include <cstdio>

#include "commands.h"

namespace gantryctl {

cli::Subcommand resume_command(Globals& g) {
  return {"resume", "Resume the paused scan, or (with SCAN) continue an interrupted one", [&g](CLI::App& c) {
            struct Args {
              std::string id;
              bool wait = false;
            };
            auto a = std::make_shared<Args>();
            c.add_option("SCAN", a->id, "An interrupted, aborted, stopped or failed scan");
            c.add_flag("--wait", a->wait, "Wait until the scan ends");
            return [&g, a] {
              const std::string path = a->id.empty() ? "/resume" : "/scans/" + url_encode(a->id) + "/resume";
              const nlohmann::json r = g.api().post(kApi + path);
              if (a->id.empty()) {
                if (g.json) print(r);
                else std::printf("scan %s runs again\n", text(r, "scan").c_str());
                return 0;
              }
              if (g.json) print(r);
              else std::printf("scan %s queued again (%d samples journaled)\n", a->id.c_str(), r.value("resumed_samples", 0));
              if (!a->wait) return 0;
              return finish(g, a->id, r.value("event_seq", std::uint64_t{0}));
            };
          }};
}

}  // namespace gantryctl
