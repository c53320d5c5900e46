// The libserialport backend: real serial ports (libserialport 0.1.1 refuses pseudo-terminals: a name
// must be /dev/* with a /sys/class/tty entry).
#include <libserialport.h>

#include <cstdio>

#include "serial_backends.h"

namespace gantry::drivers {
namespace {

std::string last_error() {
  char* m = sp_last_error_message();
  std::string s = m ? m : "unknown error";
  sp_free_error_message(m);
  return s;
}

class LibserialportLink final : public SerialLink {
 public:
  LibserialportLink(SerialOptions o, std::string device) : o_(std::move(o)), device_(std::move(device)) {}
  ~LibserialportLink() override { close(); }

  hw::Status open() override {
    close();
    if (sp_get_port_by_name(o_.device.c_str(), &port_) != SP_OK) {
      port_ = nullptr;
      return fault(hw::FaultKind::disconnected, "libserialport finds no port " + o_.device + ": " + last_error() +
                                                    " (a pseudo-terminal needs \"backend\": \"termios\")");
    }
    if (sp_open(port_, SP_MODE_READ_WRITE) != SP_OK) {
      const std::string e = last_error();
      close();
      return fault(hw::FaultKind::disconnected, "cannot open: " + e);
    }
    const sp_parity parity = o_.parity == 'E' ? SP_PARITY_EVEN : o_.parity == 'O' ? SP_PARITY_ODD : SP_PARITY_NONE;
    if (sp_set_baudrate(port_, o_.baud) != SP_OK || sp_set_bits(port_, o_.data_bits) != SP_OK ||
        sp_set_parity(port_, parity) != SP_OK || sp_set_stopbits(port_, o_.stop_bits) != SP_OK ||
        sp_set_flowcontrol(port_, SP_FLOWCONTROL_NONE) != SP_OK) {
      const std::string e = last_error();
      close();
      return fault(hw::FaultKind::failed, "cannot set the line: " + e);
    }
    sp_flush(port_, SP_BUF_BOTH);
    return {};
  }

  void close() override {
    if (port_) {
      sp_close(port_);
      sp_free_port(port_);
    }
    port_ = nullptr;
  }

  bool is_open() const override { return port_ != nullptr; }

  hw::Status write(std::string_view bytes, double timeout_s) override {
    if (!port_) return fault(hw::FaultKind::disconnected, "not open");
    const int n = sp_blocking_write(port_, bytes.data(), bytes.size(), ms(timeout_s));
    if (n < 0) return lost();
    if (static_cast<std::size_t>(n) < bytes.size()) return fault(hw::FaultKind::timeout, "write not accepted in time");
    return {};
  }

  hw::Result<std::string> read_some(double timeout_s) override {
    if (!port_) return fault(hw::FaultKind::disconnected, "not open");
    char buf[512];
    const int n = sp_blocking_read_next(port_, buf, sizeof buf, ms(timeout_s));
    if (n < 0) return lost();
    if (n == 0) return fault(hw::FaultKind::timeout, "nothing received");
    return std::string(buf, static_cast<std::size_t>(n));
  }

  void discard_input() override {
    if (port_) sp_flush(port_, SP_BUF_INPUT);
  }

  std::string describe() const override { return describe_serial(o_, "libserialport"); }

 private:
  static unsigned ms(double s) { return static_cast<unsigned>(std::max(1.0, s * 1000)); }
  hw::Fault fault(hw::FaultKind k, const std::string& m) const { return {k, device_, m + " (" + describe() + ")"}; }
  hw::Fault lost() {
    const std::string e = last_error();
    close();
    return fault(hw::FaultKind::disconnected, "link lost: " + e);
  }
  SerialOptions o_;
  std::string device_;
  sp_port* port_ = nullptr;
};

}  // namespace

std::unique_ptr<SerialLink> make_libserialport_link(const SerialOptions& o, std::string device) {
  return std::make_unique<LibserialportLink>(o, std::move(device));
}

}  // namespace gantry::drivers
