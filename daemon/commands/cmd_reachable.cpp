#include <cstdio>
#include <memory>

#include "base/output_file.h"
#include "brdf/merl_grid.h"
#include "commands.h"
#include "gantry/reachability.h"
#include "gantryd/engine/backends.h"
#include "gantryd/engine/gantry_model.h"

namespace gantry::daemon::cli {

Action add_reachable(CLI::App& app) {
  struct Args {
    std::string config, out;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--config", a->config, "Gantry description (JSON)")->required();
  app.add_option("--out", a->out, "MASK.bin to write (1,458,000 bytes, 1 = measurable)")->required();
  return [a] {
    const auto g = GantryModel::load(a->config);
    const GantryConfig& cfg = g.config;
    validate_devices(cfg);  // the whole description, as dry-run and the service read it
    brdf::check_output_target(a->out, "MASK.bin");
    const auto mask = reachable_mask(*g.planner);
    brdf::write_output_file(a->out, std::string_view(reinterpret_cast<const char*>(mask.data()), mask.size()), "MASK.bin");
    long n = 0;
    for (auto m : mask) n += m;
    std::printf("%s: %ld of %zu horizon-valid cells reachable (%.1f %%) -> %s\n", cfg.name.c_str(), n,
                brdf::merl::horizon_valid_cells().size(), 100.0 * n / brdf::merl::horizon_valid_cells().size(),
                a->out.c_str());
    return 0;
  };
}

}  // namespace gantry::daemon::cli
