// gantryctl: the technician's command line over gantryd's HTTP API (docs/cli.md). Exit codes in
// api_client.h; each subcommand in its cmd_*.cpp.
#include <cstdio>

#include "commands.h"

int main(int argc, char** argv) {
  using namespace gantryctl;
  Globals g;
  std::vector<cli::Subcommand> subs = {scan_command(g), qc_command(g), reference_command(g), watch_command(g), status_command(g),
                                       resume_command(g)};
  for (auto& s : request_commands(g)) subs.push_back(std::move(s));
  subs.push_back(history_command(g));
  subs.push_back(fetch_command(g));
  cli::ToolHooks hooks;
  hooks.options = [&](CLI::App& app) {
    app.add_option("--url", g.url, "The service (default $GANTRY_URL, else http://127.0.0.1:8750)");
    app.add_option("--token-file", g.token_file, "Bearer token file (default $GANTRY_TOKEN_FILE)");
    app.add_flag("--json", g.json, "Machine-readable output: JSON objects, one per line");
  };
  // A refused or failed call: the service's words and the exit code of the refusal.
  hooks.exit_code = [](const std::exception& e, const std::string& who) -> std::optional<int> {
    const auto* call = dynamic_cast<const CallError*>(&e);
    if (!call) return std::nullopt;
    std::fprintf(stderr, "%s: %s\n", who.c_str(), call->what());
    return call->exit_code();
  };
  return cli::run_tool("gantryctl", "gantryctl - drive gantryd over its HTTP API (docs/cli.md)", subs, argc, argv, {}, hooks);
}
