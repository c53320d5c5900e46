#pragma once
// gantryctl's subcommands, one file each (cmd_*.cpp), and what they share: the service's endpoint
// from the tool's options, the client made from it on first use, and the output forms (docs/cli.md).
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "api_client.h"
#include "cli/run_tool.h"

namespace gantryctl {

// The tool's own options (--url, --token-file, --json) and the client they make.
struct Globals {
  std::string url, token_file;
  bool json = false;
  // The client of --url or $GANTRY_URL with the token of --token-file or $GANTRY_TOKEN_FILE (refused,
  // as by the service, when others can read the file).
  ApiClient& api();

 private:
  std::unique_ptr<ApiClient> api_;
};

inline const std::string kApi = "/api/v1";

// Output: one JSON object per line (--json), or the technician's words.
void print(const nlohmann::json& j);
std::string text(const nlohmann::json& j, const char* key);   // a string member, or "-"
std::string num(const nlohmann::json& j, const char* key, const char* fmt = "%.4f");
// A finished scan's one-line summary.
void summary(const nlohmann::json& record);
// Follows scan `id` to its end, prints it, and gives the exit code of its status.
int finish(Globals& g, const std::string& id, std::uint64_t after_seq);

cli::Subcommand scan_command(Globals& g);
cli::Subcommand qc_command(Globals& g);
cli::Subcommand status_command(Globals& g);
cli::Subcommand resume_command(Globals& g);
cli::Subcommand history_command(Globals& g);
cli::Subcommand fetch_command(Globals& g);
cli::Subcommand watch_command(Globals& g);
cli::Subcommand reference_command(Globals& g);
// The requests without a body: pause, abort, estop, reset, home, cancel SCAN.
std::vector<cli::Subcommand> request_commands(Globals& g);

}  // namespace gantryctl
