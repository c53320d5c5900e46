// gantryd: the acquisition controller (docs/cli.md, docs/operations.md). Without a subcommand, the
// service (HTTP API, job queue, history); the subcommands plan, export the reachable cells, check the
// devices and run whole scans on the simulated gantry in one process.
#include "cli/run_tool.h"
#include "commands.h"
#include "journal_logger.h"

int main(int argc, char** argv) {
  namespace c = gantry::daemon::cli;
  cli::ToolHooks hooks;
  hooks.logger = c::journal_logger;
  return cli::run_tool("gantryd", "gantryd - gantry reflectance acquisition controller\n  gantryd --config FILE [--listen 127.0.0.1:PORT] [--data DIR]   runs the service",
                             {{"plan", "Plan poses and scan order for a direction set; moves nothing", c::add_plan},
                              {"reachable", "Export the MERL cells this gantry can measure (MASK.bin)", c::add_reachable},
                              {"dry-run", "A whole scan in one process on the simulated gantry", c::add_dry_run},
                              {"check", "Connect every device; print its identity, state and a verdict", c::add_check},
                              {"budget", "Scan time against expected error for n = 1..N samples (table, JSON, PNG)", c::add_budget},
                              {"qc-study", "Early-stop statistics of QC jobs on simulated parts (benchmark)", c::add_qc_study},
                              {"soak", "Back-to-back simulated scans through the service under client load (benchmark)", c::add_soak}},
                             argc, argv, c::add_serve, hooks);
}
