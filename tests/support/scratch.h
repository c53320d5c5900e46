#pragma once
// Scratch space of one test process under the temp directory, named PREFIX-NAME-PID so that parallel
// ctest runs never share it. Every path handed out, and any file beside it whose name extends it
// (PREFIX-NAME-PID-sim.json), is removed when the process that asked for it exits normally;
// GANTRY_KEEP_TEST_FILES=1 keeps them to look at.
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace test {

class ScratchRegistry {
 public:
  void add(const std::filesystem::path& p) {
    std::lock_guard lock(mutex_);
    paths_.push_back(p);
  }
  ~ScratchRegistry() {
    if (::getpid() != owner_) return;  // a forked child exiting must not remove its parent's files
    if (const char* keep = std::getenv("GANTRY_KEEP_TEST_FILES"); keep && std::string(keep) == "1") return;
    for (const auto& p : paths_) remove_with_siblings(p);
  }

 private:
  static void remove_with_siblings(const std::filesystem::path& p) {
    std::error_code ec;
    const std::string stem = p.filename().string();
    for (const auto& e : std::filesystem::directory_iterator(p.parent_path(), ec)) {
      const std::string n = e.path().filename().string();
      // PREFIX-NAME-PID itself or PREFIX-NAME-PID followed by a non-digit (not another process's PID).
      if (n.rfind(stem, 0) == 0 && (n.size() == stem.size() || !std::isdigit(static_cast<unsigned char>(n[stem.size()]))))
        std::filesystem::remove_all(e.path(), ec);
    }
  }
  std::mutex mutex_;
  std::vector<std::filesystem::path> paths_;
  pid_t owner_ = ::getpid();
};

inline ScratchRegistry& scratch_registry() {
  static ScratchRegistry r;
  return r;
}

inline std::filesystem::path scratch_path(const std::string& prefix, const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / (prefix + "-" + name + "-" + std::to_string(::getpid()));
  scratch_registry().add(p);
  return p;
}

// A fresh, empty folder (emptied if a previous call left files).
inline std::filesystem::path scratch_folder(const std::string& prefix, const std::string& name) {
  const std::filesystem::path p = scratch_path(prefix, name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace test
