#include "sim/peers/pty_pair.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <vector>

namespace gantry::sim::peers {

PtyPair::PtyPair(const std::filesystem::path& dir, const std::string& name, bool wait)
    : device_(dir / name), peer_(dir / (name + ".peer")) {
  const std::string a = "pty,rawer,echo=0,link=" + device_.string();
  const std::string b = "pty,rawer,echo=0,link=" + peer_.string();
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("cannot start socat: fork failed");
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(1);
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) {
      dup2(null, 0);
      dup2(null, 1);
      dup2(null, 2);
    }
    execlp("socat", "socat", a.c_str(), b.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (wait) ready();
}

void PtyPair::ready() {
  if (pid_ < 0) throw std::runtime_error("socat for " + device_.string() + " is not running");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!(std::filesystem::exists(device_) && std::filesystem::exists(peer_))) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error(WIFEXITED(status) && WEXITSTATUS(status) == 127
                                   ? "cannot start socat (is it installed? scripts/setup installs it)"
                                   : "socat exited before making the pty pair " + device_.string());
    }
    if (std::chrono::steady_clock::now() > end) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
      throw std::runtime_error("socat made no pty pair at " + device_.string() + " within 5 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

PtyPair::~PtyPair() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
}

TempDir::TempDir(const std::string& prefix) {
  std::string t = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  std::vector<char> buf(t.begin(), t.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) throw std::runtime_error("cannot make a temporary folder under " + t);
  path_ = buf.data();
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace gantry::sim::peers
