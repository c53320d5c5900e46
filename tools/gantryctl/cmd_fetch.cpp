#include <cstdio>
#include <filesystem>
#include <regex>

#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "commands.h"

namespace gantryctl {
namespace {

namespace fs = std::filesystem;

// A file name as the service lists it: NAME or frames/NAME, nothing that leaves the output folder.
bool safe_file_name(const std::string& n) {
  static const std::regex re(R"((frames/)?[A-Za-z0-9_][A-Za-z0-9._-]{0,127})");
  return n.size() <= 135 && std::regex_match(n, re);
}

// One scan per folder: a folder that holds anything must hold this scan (its .gantry-scan names it).
void require_folder_for(const std::string& out, const std::string& id, const fs::path& marker) {
  if (fs::exists(out) && !fs::is_directory(out)) throw brdf::InputError("--out " + out + ": exists and is not a folder");
  if (!fs::is_directory(out) || fs::is_empty(out)) return;
  const std::string held = fs::is_regular_file(fs::symlink_status(marker)) ? brdf::read_file_unnoted(marker, 256, "scan marker") : "";
  if (held != id + "\n")
    throw brdf::InputError("--out " + out + ": holds " + (held.empty() ? std::string("other files") : "scan " + held.substr(0, held.size() - 1)) +
                           "; fetch into an empty folder (or one holding scan " + id + ")");
}

// The files as one set: all fetched under temporary names, then renamed into place.
int fetch(Globals& g, const std::string& id, const std::string& out) {
  const std::string base = kApi + "/scans/" + url_encode(id);
  const nlohmann::json list = g.api().get(base + "/files");
  const fs::path marker = fs::path(out) / ".gantry-scan";
  require_folder_for(out, id, marker);
  brdf::OutputSet set;
  std::size_t n = 0, bytes = 0;
  for (const auto& f : list.value("files", nlohmann::json::array())) {
    if (!f.is_string() || !safe_file_name(f.get<std::string>()))
      throw CallError(kFailure, "the service listed a file name that is not safe: " + f.dump().substr(0, 80));
    const std::string name = f.get<std::string>();
    const fs::path target = fs::path(out) / name;
    fs::create_directories(target.parent_path());
    const std::string data = g.api().get_bytes(base + "/files/" + name);
    brdf::write_output_file(set.add(target, "fetched file"), data, "fetched file");
    ++n;
    bytes += data.size();
  }
  brdf::write_output_file(set.add(marker, "scan marker"), id + "\n", "scan marker");
  set.commit();
  if (g.json) print({{"scan", id}, {"files", n}, {"bytes", bytes}, {"out", out}});
  else std::printf("%zu files (%zu bytes) of scan %s -> %s\n", n, bytes, id.c_str(), out.c_str());
  return 0;
}

}  // namespace

cli::Subcommand fetch_command(Globals& g) {
  return {"fetch", "Download a scan's files (report.json, reconstruction.binary, PNGs, journal)", [&g](CLI::App& c) {
            auto id = std::make_shared<std::string>(), out = std::make_shared<std::string>();
            c.add_option("SCAN", *id, "The scan")->required();
            c.add_option("--out", *out, "Output folder")->required();
            return [&g, id, out] { return fetch(g, *id, *out); };
          }};
}

}  // namespace gantryctl
