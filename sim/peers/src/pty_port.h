#pragma once
// The emulator's end of a pseudo-terminal pair: raw, non-blocking, with a poll for input.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

namespace gantry::sim::peers {

class PtyPort {
 public:
  explicit PtyPort(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ < 0) throw std::runtime_error("peer: cannot open " + path);
    termios t{};
    if (tcgetattr(fd_, &t) == 0) {
      cfmakeraw(&t);
      tcsetattr(fd_, TCSANOW, &t);
    }
  }
  ~PtyPort() { ::close(fd_); }
  PtyPort(const PtyPort&) = delete;
  PtyPort& operator=(const PtyPort&) = delete;

  // Bytes that arrive within timeout_ms ("" if none).
  std::string read(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0 || !(p.revents & POLLIN)) return {};
    char buf[256];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }
  void write(const std::string& s) {
    std::size_t off = 0;
    for (int tries = 0; off < s.size() && tries < 1000; ++tries) {
      const ssize_t n = ::write(fd_, s.data() + off, s.size() - off);
      if (n > 0) off += static_cast<std::size_t>(n);
      else {
        pollfd p{fd_, POLLOUT, 0};
        poll(&p, 1, 10);
      }
    }
  }

 private:
  int fd_ = -1;
};

}  // namespace gantry::sim::peers
