// `gantryctl reference add NAME SCAN | list | remove NAME`: names for golden scans, which QC jobs take
// as their reference (`gantryctl qc --reference NAME`; docs/qc.md, docs/api.md).
#include <cstdio>

#include "commands.h"

namespace gantryctl {

cli::Subcommand reference_command(Globals& g) {
  return {"reference", "Name a complete scan as a QC reference, list the names, or remove one", [&g](CLI::App& c) {
            c.require_subcommand(1, 1);
            auto name = std::make_shared<std::string>(), scan = std::make_shared<std::string>();
            CLI::App* add = c.add_subcommand("add", "Give the complete scan SCAN the reference name NAME");
            add->add_option("NAME", *name, "The name (letters, digits, . _ -), e.g. golden-blue")->required();
            add->add_option("SCAN", *scan, "The scan's id")->required();
            CLI::App* list = c.add_subcommand("list", "The reference names and their scans");
            CLI::App* remove = c.add_subcommand("remove", "Remove a reference name (the scan stays)");
            remove->add_option("NAME", *name, "The name")->required();
            return [&g, name, scan, add, list, remove]() -> int {
              if (add->parsed()) {
                const nlohmann::json r = g.api().post(kApi + "/references", {{"name", *name}, {"scan", *scan}});
                if (g.json) print(r);
                else std::printf("reference %s names scan %s (gantryctl qc --reference %s)\n", name->c_str(), scan->c_str(), name->c_str());
                return kOk;
              }
              if (remove->parsed()) {
                const nlohmann::json r = g.api().post(kApi + "/references/" + url_encode(*name) + "/remove");
                if (g.json) print(r);
                else std::printf("reference %s removed (its scan stays)\n", name->c_str());
                return kOk;
              }
              (void)list;
              const nlohmann::json r = g.api().get(kApi + "/references");
              if (g.json) {
                print(r);
                return kOk;
              }
              std::printf("%-24s %-20s %-20s %-16s %5s %-20s\n", "reference", "scan", "scan name", "material", "n", "named");
              for (const auto& x : r.value("references", nlohmann::json::array()))
                std::printf("%-24s %-20s %-20s %-16s %5s %-20s\n", text(x, "name").c_str(), text(x, "scan").c_str(),
                            text(x, "scan_name").substr(0, 20).c_str(), text(x, "material").substr(0, 16).c_str(), num(x, "n", "%.0f").c_str(),
                            text(x, "named_at").c_str());
              return kOk;
            };
          }};
}

}  // namespace gantryctl
