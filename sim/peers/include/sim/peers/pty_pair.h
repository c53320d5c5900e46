#pragma once
// A pseudo-terminal pair made by socat: the device end for the driver and the peer end for an
// emulator, as symbolic links in a folder. socat dies with the thread that started it
// (PR_SET_PDEATHSIG) and is stopped by the destructor, so no peer outlives its test or command.
#include <filesystem>
#include <string>
#include <sys/types.h>

namespace gantry::sim::peers {

class PtyPair {
 public:
  // Starts socat and, unless `wait` is false, waits (at most 5 s) for both ends; throws
  // std::runtime_error saying why not. socat takes about 20 ms to start: pairs made with `wait`
  // false start together, and each is ready() before either end is opened.
  PtyPair(const std::filesystem::path& dir, const std::string& name, bool wait = true);
  void ready();  // waits for both ends as the constructor does
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  const std::filesystem::path& device() const { return device_; }  // the driver's end
  const std::filesystem::path& peer() const { return peer_; }      // the emulator's end

 private:
  std::filesystem::path device_, peer_;
  pid_t pid_ = -1;
};

// A fresh folder under the system's temporary folder (/tmp/gantry-XXXXXX), removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "gantry");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace gantry::sim::peers
