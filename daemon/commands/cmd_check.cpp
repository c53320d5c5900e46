#include <cstdio>
#include <memory>

#include "commands.h"
#include "gantry/config.h"
#include "gantryd/engine/device_check.h"
#include "gantryd/engine/truth_material.h"

namespace gantry::daemon::cli {

Action add_check(CLI::App& app) {
  struct Args {
    std::string config;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--config", a->config, "Gantry description (JSON)")->required();
  app.add_flag("--json", a->json, "Print one JSON object instead of the table");
  return [a] {
    const GantryConfig g = load_gantry_config(a->config);
    // A simulated gantry (in-process or behind protocol peers) images the default material.
    BackendOptions bo;
    bo.sim_material = open_truth_material(std::string(kDefaultMaterial));
    Devices d = make_devices(g, std::move(bo));
    const auto checks = check_devices(g, d);
    int failed = 0;
    for (const auto& c : checks) failed += c.verdict == DeviceCheck::Verdict::failed;
    if (a->json) {
      std::printf("%s\n", check_json(checks).dump().c_str());
      return failed ? 1 : 0;
    }
    std::printf("%s (%s)\n", g.file.c_str(), g.name.c_str());
    std::printf("%-12s %-13s %-10s %s\n", "device", "backend", "verdict", "identity / state");
    for (const auto& c : checks) {
      std::printf("%-12s %-13s %-10s %s\n", c.device.c_str(), c.backend.c_str(), verdict_name(c.verdict),
                  c.identity.empty() ? "-" : c.identity.c_str());
      if (!c.state.empty()) std::printf("%-12s %-13s %-10s %s\n", "", "", "", c.state.c_str());
      if (!c.reason.empty()) std::printf("%-12s %-13s %-10s %s\n", "", "", "", c.reason.c_str());
    }
    std::string attention;
    for (const auto& c : checks)
      if (c.verdict == DeviceCheck::Verdict::attention) attention += (attention.empty() ? "" : ", ") + c.device;
    std::printf("%s: %zu of %zu devices answer%s\n", failed ? "FAILED" : "ok", checks.size() - failed, checks.size(),
                attention.empty() ? "" : ("; needing attention: " + attention).c_str());
    return failed ? 1 : 0;
  };
}

}  // namespace gantry::daemon::cli
