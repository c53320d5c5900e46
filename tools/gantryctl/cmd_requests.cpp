#include <cstdio>

#include "commands.h"

namespace gantryctl {
namespace {

using Say = std::string (*)(const nlohmann::json&);

std::string scan_of(const nlohmann::json& r) { return text(r, "scan"); }

std::string said_pause(const nlohmann::json& r) {
  return "scan " + scan_of(r) + " pauses after its current sample; `gantryctl resume` goes on";
}
std::string said_abort(const nlohmann::json& r) {
  return "scan " + scan_of(r) + " is aborting; its journal is kept (`gantryctl resume " + scan_of(r) + "` continues it)";
}
std::string said_estop(const nlohmann::json& r) {
  std::string s = "EMERGENCY STOP: every axis stopped";
  if (r.contains("scan") && r["scan"].is_string()) s += ", scan " + scan_of(r) + " stopped (resumable)";
  if (r.contains("fault") && r["fault"].is_string()) s += "; stopping reported: " + r["fault"].get<std::string>();
  return s + "; latched until `gantryctl reset`";
}
std::string said_reset(const nlohmann::json& r) { return "emergency stop cleared; the service is " + text(r, "state"); }
std::string said_home(const nlohmann::json&) { return "every axis homed"; }
std::string said_cancel(const nlohmann::json& r) { return "scan " + scan_of(r) + " removed from the queue (cancelled)"; }

int post(Globals& g, const std::string& path, Say say) {
  const nlohmann::json r = g.api().post(kApi + path);
  if (g.json) print(r);
  else std::printf("%s\n", say(r).c_str());
  return 0;
}

cli::Subcommand plain(Globals& g, const char* name, const char* help, const char* path, Say say) {
  return {name, help, [&g, path, say](CLI::App&) { return [&g, path, say] { return post(g, path, say); }; }};
}

}  // namespace

std::vector<cli::Subcommand> request_commands(Globals& g) {
  std::vector<cli::Subcommand> v = {
      plain(g, "pause", "Pause the running scan after its current sample", "/pause", said_pause),
      plain(g, "abort", "Abort the running scan (its journal is kept; it can resume)", "/abort", said_abort),
      plain(g, "estop", "Emergency stop: every axis now; latched until `gantryctl reset`", "/estop", said_estop),
      plain(g, "reset", "Clear a latched emergency stop", "/reset", said_reset),
      plain(g, "home", "Home the axes", "/home", said_home),
  };
  v.push_back({"cancel", "Remove a queued scan from the queue", [&g](CLI::App& c) {
                 auto id = std::make_shared<std::string>();
                 c.add_option("SCAN", *id, "The queued scan")->required();
                 return [&g, id] { return post(g, "/scans/" + url_encode(*id) + "/cancel", said_cancel); };
               }});
  return v;
}

}  // namespace gantryctl
