// The termios backend: any character device, pseudo-terminals included.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "gantry/hw/clock.h"
#include "../text.h"
#include "serial_backends.h"

namespace gantry::drivers {
namespace {

speed_t speed_of(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
  }
  return B0;
}

class TermiosLink final : public SerialLink {
 public:
  TermiosLink(SerialOptions o, std::string device) : o_(std::move(o)), device_(std::move(device)) {}
  ~TermiosLink() override { close(); }

  hw::Status open() override {
    close();
    const speed_t speed = speed_of(o_.baud);
    if (speed == B0) return fault(hw::FaultKind::invalid_argument, "baud rate " + std::to_string(o_.baud) + " not supported by termios");
    fd_ = ::open(o_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ < 0) return fault(hw::FaultKind::disconnected, "cannot open: " + std::string(std::strerror(errno)));
    termios t{};
    if (tcgetattr(fd_, &t) != 0) {
      const int e = errno;
      close();
      return fault(hw::FaultKind::failed, "not a terminal: " + std::string(std::strerror(e)));
    }
    cfmakeraw(&t);
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~(CSIZE | PARENB | PARODD | CSTOPB);
    t.c_cflag |= o_.data_bits == 7 ? CS7 : o_.data_bits == 6 ? CS6 : o_.data_bits == 5 ? CS5 : CS8;
    if (o_.parity != 'N') t.c_cflag |= PARENB | (o_.parity == 'O' ? PARODD : 0);
    if (o_.stop_bits == 2) t.c_cflag |= CSTOPB;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (tcsetattr(fd_, TCSANOW, &t) != 0) {
      const int e = errno;
      close();
      return fault(hw::FaultKind::failed, "cannot set the line: " + std::string(std::strerror(e)));
    }
    tcflush(fd_, TCIOFLUSH);
    return {};
  }

  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  bool is_open() const override { return fd_ >= 0; }

  hw::Status write(std::string_view bytes, double timeout_s) override {
    if (fd_ < 0) return fault(hw::FaultKind::disconnected, "not open");
    const double end = hw::steady_now_s() + timeout_s;
    std::size_t off = 0;
    while (off < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + off, bytes.size() - off);
      if (n > 0) {
        off += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EINTR) return lost(errno);
      const double left = end - hw::steady_now_s();
      if (left <= 0) return fault(hw::FaultKind::timeout, "write not accepted within " + shortest(timeout_s) + " s");
      pollfd p{fd_, POLLOUT, 0};
      poll(&p, 1, static_cast<int>(left * 1000) + 1);
    }
    return {};
  }

  hw::Result<std::string> read_some(double timeout_s) override {
    if (fd_ < 0) return fault(hw::FaultKind::disconnected, "not open");
    const double end = hw::steady_now_s() + timeout_s;
    char buf[512];
    while (true) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n > 0) return std::string(buf, static_cast<std::size_t>(n));
      if (n < 0 && errno != EAGAIN && errno != EINTR) return lost(errno);
      const double left = end - hw::steady_now_s();
      if (left <= 0) return fault(hw::FaultKind::timeout, "nothing received");
      pollfd p{fd_, POLLIN, 0};
      const int r = poll(&p, 1, static_cast<int>(left * 1000) + 1);
      if (r > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) && !(p.revents & POLLIN)) return lost(EIO);
    }
  }

  void discard_input() override {
    if (fd_ >= 0) tcflush(fd_, TCIFLUSH);
  }

  std::string describe() const override { return describe_serial(o_, "termios"); }

 private:
  hw::Fault fault(hw::FaultKind k, const std::string& m) const { return {k, device_, m + " (" + describe() + ")"}; }
  hw::Fault lost(int e) {
    close();
    return fault(hw::FaultKind::disconnected, "link lost: " + std::string(std::strerror(e)));
  }
  SerialOptions o_;
  std::string device_;
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<SerialLink> make_termios_link(const SerialOptions& o, std::string device) {
  return std::make_unique<TermiosLink>(o, std::move(device));
}

}  // namespace gantry::drivers
