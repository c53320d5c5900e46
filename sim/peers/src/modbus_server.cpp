#include "sim/peers/modbus_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <modbus/modbus.h>

#include "base/rng.h"

namespace gantry::sim::peers {
namespace {

// CRC-16/MODBUS (polynomial 0xA001 reflected, initial 0xFFFF), low byte sent first.
std::uint16_t crc16(const std::uint8_t* p, std::size_t n) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1) ? (crc >> 1) ^ 0xA001 : crc >> 1;
  }
  return crc;
}

void send_all(int fd, const std::vector<std::uint8_t>& bytes) {
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

}  // namespace

struct ModbusServer::Ctx {
  modbus_t* ctx = nullptr;
  modbus_mapping_t* map = nullptr;
  int listen_fd = -1;
  std::vector<int> clients;
  brdf::Rng rng{7};
  ~Ctx() {
    for (int c : clients) ::close(c);
    if (listen_fd >= 0) ::close(listen_fd);
    if (ctx) {
      modbus_close(ctx);
      modbus_free(ctx);
    }
    if (map) modbus_mapping_free(map);
  }
};

ModbusServer::ModbusServer(std::variant<TcpListen, SerialDevice> where, int slave, std::shared_ptr<RegisterDevice> device)
    : where_(std::move(where)), slave_(slave), device_(std::move(device)) {}

ModbusServer::~ModbusServer() { stop(); }

void ModbusServer::start() {
  if (thread_.joinable()) return;
  ctx_ = std::make_unique<Ctx>();
  ctx_->map = modbus_mapping_new_start_address(0, 0, 0, 0, 0, device_->register_count(), 0, 0);
  if (!ctx_->map) throw std::runtime_error("modbus peer: cannot allocate the register map");
  if (const auto* t = std::get_if<TcpListen>(&where_)) {
    ctx_->ctx = modbus_new_tcp(t->host.c_str(), t->port);
    if (!ctx_->ctx) throw std::runtime_error("modbus peer: " + std::string(modbus_strerror(errno)));
    ctx_->listen_fd = modbus_tcp_listen(ctx_->ctx, 8);
    if (ctx_->listen_fd < 0)
      throw std::runtime_error("modbus peer: cannot listen on " + t->host + ":" + std::to_string(t->port) + ": " +
                               modbus_strerror(errno));
    sockaddr_in a{};
    socklen_t len = sizeof a;
    getsockname(ctx_->listen_fd, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  } else {
    const auto& s = std::get<SerialDevice>(where_);
    ctx_->ctx = modbus_new_rtu(s.path.c_str(), s.baud, s.parity, s.data_bits, s.stop_bits);
    if (!ctx_->ctx) throw std::runtime_error("modbus peer: " + std::string(modbus_strerror(errno)));
    if (modbus_connect(ctx_->ctx) != 0)
      throw std::runtime_error("modbus peer: cannot open " + s.path + ": " + modbus_strerror(errno) +
                               (s.parity != 'N' ? " (a pseudo-terminal keeps no parity bit: use parity none)" : ""));
    modbus_flush(ctx_->ctx);  // requests sent while no drive listened are not answered late
  }
  modbus_set_slave(ctx_->ctx, slave_);
  stop_ = false;
  thread_ = std::thread([this] { serve(); });
}

void ModbusServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  ctx_.reset();
}

std::string ModbusServer::endpoint() const {
  if (const auto* t = std::get_if<TcpListen>(&where_)) return t->host + ":" + std::to_string(port_);
  return std::get<SerialDevice>(where_).path;
}

void ModbusServer::inject(LinkFault f, int count) {
  std::lock_guard lock(fault_mutex_);
  for (int i = 0; i < count; ++i) faults_.push_back(f);
}

bool ModbusServer::take_fault(LinkFault* f) {
  std::lock_guard lock(fault_mutex_);
  if (faults_.empty()) return false;
  *f = faults_.front();
  faults_.erase(faults_.begin());
  return true;
}

void ModbusServer::serve() {
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  const bool tcp = std::holds_alternative<TcpListen>(where_);
  while (!stop_) {
    std::vector<pollfd> fds;
    if (tcp) {
      fds.push_back({ctx_->listen_fd, POLLIN, 0});
      for (int c : ctx_->clients) fds.push_back({c, POLLIN, 0});
    } else {
      fds.push_back({modbus_get_socket(ctx_->ctx), POLLIN, 0});
    }
    if (poll(fds.data(), fds.size(), 20) <= 0) continue;
    if (tcp && (fds[0].revents & POLLIN)) {
      const int c = accept(ctx_->listen_fd, nullptr, nullptr);
      if (c >= 0) ctx_->clients.push_back(c);
    }
    for (std::size_t i = tcp ? 1 : 0; i < fds.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const int fd = fds[i].fd;
      modbus_set_socket(ctx_->ctx, fd);
      const int rc = modbus_receive(ctx_->ctx, query);
      if (rc > 0) {
        handle(fd, query, rc);
      } else if (rc < 0 && tcp) {
        ::close(fd);
        ctx_->clients.erase(std::remove(ctx_->clients.begin(), ctx_->clients.end(), fd), ctx_->clients.end());
      } else if (rc < 0) {
        modbus_flush(ctx_->ctx);
      }
    }
  }
}

void ModbusServer::handle(int fd, const std::uint8_t* q, int length) {
  ++requests_;
  const bool tcp = std::holds_alternative<TcpListen>(where_);
  const int h = modbus_get_header_length(ctx_->ctx);
  const std::uint8_t function = q[h];
  device_->refresh(ctx_->map->tab_registers);
  LinkFault f;
  if (!take_fault(&f)) {
    if (modbus_reply(ctx_->ctx, q, length, ctx_->map) < 0) return;
    const int address = (q[h + 1] << 8) | q[h + 2];
    int count = 0;
    if (function == MODBUS_FC_WRITE_SINGLE_REGISTER) count = 1;
    if (function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) count = (q[h + 3] << 8) | q[h + 4];
    if (count > 0 && address + count <= device_->register_count()) device_->written(ctx_->map->tab_registers, address, count);
    return;
  }
  // A raw exception frame from `unit` with `code`, framed for this transport.
  auto exception_frame = [&](int unit, int code) {
    std::vector<std::uint8_t> b;
    if (tcp) {
      b = {q[0], q[1], 0, 0, 0, 3, static_cast<std::uint8_t>(unit), static_cast<std::uint8_t>(function | 0x80),
           static_cast<std::uint8_t>(code)};
    } else {
      b = {static_cast<std::uint8_t>(unit), static_cast<std::uint8_t>(function | 0x80), static_cast<std::uint8_t>(code)};
      const std::uint16_t crc = crc16(b.data(), b.size());
      b.push_back(crc & 0xff);
      b.push_back(crc >> 8);
    }
    return b;
  };
  const int unit = tcp ? q[6] : slave_;
  switch (f) {
    case LinkFault::no_reply:
      return;
    case LinkFault::illegal_address:
      modbus_reply_exception(ctx_->ctx, q, MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
      return;
    case LinkFault::server_failure:
      modbus_reply_exception(ctx_->ctx, q, MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE);
      return;
    case LinkFault::busy:
      modbus_reply_exception(ctx_->ctx, q, MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY);
      return;
    case LinkFault::wrong_slave:
      send_all(fd, exception_frame(tcp ? unit + 1 : (slave_ % 247) + 1, tcp ? MODBUS_EXCEPTION_GATEWAY_TARGET : 4));
      return;
    case LinkFault::drop_connection:
      if (tcp) {
        ::shutdown(fd, SHUT_RDWR);
      }
      return;
    case LinkFault::bad_crc: {
      auto b = exception_frame(unit, 4);
      if (tcp) b[1] ^= 0xFF;  // TCP has no CRC: a reply to another transaction instead
      else b.back() ^= 0x5A;
      send_all(fd, b);
      return;
    }
    case LinkFault::garbage: {
      std::vector<std::uint8_t> b(1 + static_cast<std::size_t>(ctx_->rng.uniform() * 20));
      for (auto& x : b) x = static_cast<std::uint8_t>(ctx_->rng.uniform() * 256);
      send_all(fd, b);
      return;
    }
    case LinkFault::short_frame: {
      auto b = exception_frame(unit, 4);
      b.resize(tcp ? 7 : 2);
      send_all(fd, b);
      return;
    }
  }
}

}  // namespace gantry::sim::peers
