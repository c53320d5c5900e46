// fuzz_replay CORPUS_DIR...: feeds every file in DIR/TARGET to that fuzz target. A target that crashes
// or throws anything but the parser's own refusal fails the test; the file is named first.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_target.h"

#define GANTRY_FUZZ_DECLARE(name) int fuzz_##name(const std::uint8_t* data, std::size_t size);
GANTRY_FUZZ_DECLARE(merl_binary)
GANTRY_FUZZ_DECLARE(nbrdf_json)
GANTRY_FUZZ_DECLARE(model_file)
GANTRY_FUZZ_DECLARE(gantry_config)
GANTRY_FUZZ_DECLARE(samples_json)
GANTRY_FUZZ_DECLARE(dirs_json)
GANTRY_FUZZ_DECLARE(mask)
GANTRY_FUZZ_DECLARE(register_map)
GANTRY_FUZZ_DECLARE(light_protocol)
GANTRY_FUZZ_DECLARE(grbl_status)
GANTRY_FUZZ_DECLARE(pixel_payload)
GANTRY_FUZZ_DECLARE(scan_request)
GANTRY_FUZZ_DECLARE(journal)
GANTRY_FUZZ_DECLARE(scan_folder)
GANTRY_FUZZ_DECLARE(plan_cache)
GANTRY_FUZZ_DECLARE(budget_table)

namespace {

struct Target {
  const char* name;
  int (*run)(const std::uint8_t*, std::size_t);
};

const Target kTargets[] = {
    {"merl_binary", fuzz_merl_binary},   {"nbrdf_json", fuzz_nbrdf_json},
    {"model_file", fuzz_model_file},     {"gantry_config", fuzz_gantry_config},
    {"samples_json", fuzz_samples_json}, {"dirs_json", fuzz_dirs_json},
    {"mask", fuzz_mask},                 {"register_map", fuzz_register_map},
    {"light_protocol", fuzz_light_protocol}, {"grbl_status", fuzz_grbl_status},
    {"pixel_payload", fuzz_pixel_payload}, {"scan_request", fuzz_scan_request},
    {"journal", fuzz_journal},           {"scan_folder", fuzz_scan_folder},
    {"plan_cache", fuzz_plan_cache},     {"budget_table", fuzz_budget_table},
};

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::fprintf(stderr, "usage: fuzz_replay CORPUS_DIR...\n");
    return 2;
  }
  int replayed = 0;
  for (int a = 1; a < argc; ++a) {
    const fs::path root = argv[a];
    if (!fs::is_directory(root)) {
      std::fprintf(stderr, "fuzz_replay: %s is not a folder\n", root.c_str());
      return 2;
    }
    for (const fs::directory_entry& d : fs::directory_iterator(root)) {
      if (!d.is_directory()) continue;
      const Target* target = nullptr;
      for (const Target& t : kTargets)
        if (d.path().filename() == t.name) target = &t;
      if (!target) {
        std::fprintf(stderr, "fuzz_replay: %s names no fuzz target\n", d.path().c_str());
        return 2;
      }
      std::vector<fs::path> files;
      for (const fs::directory_entry& f : fs::directory_iterator(d.path()))
        if (f.is_regular_file()) files.push_back(f.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::fprintf(stderr, "%s %s\n", target->name, f.c_str());
        try {
          target->run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "fuzz_replay: %s on %s threw %s\n", target->name, f.c_str(), e.what());
          return 1;
        }
        ++replayed;
      }
    }
  }
  std::printf("fuzz_replay: %d inputs, no failure\n", replayed);
  return replayed > 0 ? 0 : 1;
}
