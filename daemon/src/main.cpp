// gantryd: the acquisition controller (docs/cli.md). This version plans, exports the reachable cells,
// checks the devices, and runs whole scans on the simulated gantry (in-process or behind protocol
// peers); the HTTP service comes with the daemon.
#include "cli/run_tool.h"
#include "commands.h"

int main(int argc, char** argv) {
  namespace c = gantry::daemon::cli;
  return cli::run_tool("gantryd", "gantryd - gantry reflectance acquisition controller",
                             {{"plan", "Plan poses and scan order for a direction set; moves nothing", c::add_plan},
                              {"reachable", "Export the MERL cells this gantry can measure (MASK.bin)", c::add_reachable},
                              {"dry-run", "A whole scan in one process on the simulated gantry", c::add_dry_run},
                              {"check", "Connect every device; print its identity, state and a verdict", c::add_check}},
                             argc, argv);
}
