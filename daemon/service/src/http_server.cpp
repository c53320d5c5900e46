#include "gantryd/service/http_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <microhttpd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdarg>
#include <cstring>
#include <fstream>
#include <list>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "base/error.h"

namespace gantry::daemon {
namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

bool iequal(const std::string& a, const std::string& b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y)); });
}

std::string address_text(const sockaddr* sa) {
  char buf[INET6_ADDRSTRLEN] = "?";
  if (!sa) return buf;
  if (sa->sa_family == AF_INET) inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(sa)->sin_addr, buf, sizeof buf);
  if (sa->sa_family == AF_INET6) inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6*>(sa)->sin6_addr, buf, sizeof buf);
  return buf;
}

// What a connection is doing, for the watchdog's deadlines.
enum class Phase { waiting, uploading, handling, streaming };

struct Conn {
  int fd = -1;
  std::string client;
  Phase phase = Phase::waiting;
  double since_s = 0;       // the phase's start; while streaming, the last time the client took data
  unsigned served = 0;      // requests answered on this connection
  bool closing = false;     // shut down by the watchdog or to make room
};

struct RequestState {
  HttpRequest req;
  std::string raw_uri;    // as sent, before percent-decoding, query included
  std::string version;    // "HTTP/1.1"
  bool begun = false;     // the access handler has seen this request
  bool refused = false;   // the body passed the limit
  bool answered = false;  // refused from its head alone
};

// Who listens on TCP `port` of this machine, from /proc (net/tcp{,6} for the socket's inode, then the
// processes' fds): "pid N (COMMAND LINE)", or empty when it cannot be told (another user's process).
std::string port_holder(int port) {
  std::set<std::string> inodes;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream f(table);
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) {
      std::istringstream in(line);
      std::string sl, local, remote, state, queues, timer, retr, uid, timeout, inode;
      in >> sl >> local >> remote >> state >> queues >> timer >> retr >> uid >> timeout >> inode;
      const auto colon = local.rfind(':');
      if (state == "0A" && colon != std::string::npos && std::stoi(local.substr(colon + 1), nullptr, 16) == port) inodes.insert(inode);
    }
  }
  std::error_code ec;
  for (const auto& proc : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (inodes.empty() || !std::all_of(pid.begin(), pid.end(), ::isdigit)) continue;
    for (const auto& fd : std::filesystem::directory_iterator(proc.path() / "fd", ec)) {
      const std::string target = std::filesystem::read_symlink(fd.path(), ec).string();
      if (target.rfind("socket:[", 0) != 0 || !inodes.count(target.substr(8, target.size() - 9))) continue;
      std::ifstream c(proc.path() / "cmdline");
      std::string cmd((std::istreambuf_iterator<char>(c)), std::istreambuf_iterator<char>());
      std::replace(cmd.begin(), cmd.end(), '\0', ' ');
      while (!cmd.empty() && cmd.back() == ' ') cmd.pop_back();
      return "pid " + pid + " (" + cmd.substr(0, 300) + ")";
    }
  }
  return {};
}

}  // namespace

const std::string* HttpRequest::param(const std::string& key) const {
  for (const auto& [k, v] : query)
    if (k == key) return &v;
  return nullptr;
}

std::vector<std::string> HttpRequest::header_values(const std::string& name) const {
  std::vector<std::string> out;
  for (const auto& [k, v] : headers)
    if (iequal(k, name)) out.push_back(v);
  return out;
}

struct HttpServer::Impl {
  HttpLimits limits;
  Handler handler;
  MHD_Daemon* daemon = nullptr;
  int port = 0;
  mutable std::mutex m;
  std::condition_variable cv;
  std::list<std::shared_ptr<Conn>> conns;  // oldest first
  std::map<std::string, unsigned> streams_of;
  unsigned streams = 0;
  Counts counts{};
  std::atomic<bool> stopping{false};
  std::thread watchdog;

  // Shuts the connection's socket down (its thread then ends it); under m.
  void close_locked(Conn& c, unsigned& counter) {
    if (c.closing) return;
    c.closing = true;
    ++counter;
    ::shutdown(c.fd, SHUT_RDWR);
  }

  double deadline_s(const Conn& c) const {
    switch (c.phase) {
      case Phase::waiting: return c.since_s + (c.served ? limits.idle_timeout_s : limits.header_timeout_s);
      case Phase::uploading: return c.since_s + limits.body_timeout_s;
      case Phase::streaming: return c.since_s + limits.stream_stall_s;
      case Phase::handling: break;
    }
    return 1e300;
  }

  void watch() {
    std::unique_lock lock(m);
    while (!stopping) {
      cv.wait_for(lock, std::chrono::milliseconds(50));
      const double t = now_s();
      for (auto& c : conns)
        if (!c->closing && t > deadline_s(*c)) close_locked(*c, c->phase == Phase::waiting && c->served ? counts.closed_idle : counts.closed_slow);
    }
  }

  // Room for a new connection: the oldest waiting connections (of `client`, or of anyone) closed
  // while there are more than `limit`; under m.
  void make_room_locked(const Conn* fresh, const std::string* client, unsigned limit) {
    unsigned open = 0;
    for (const auto& c : conns)
      if (!c->closing && (!client || c->client == *client)) ++open;
    for (auto& c : conns) {
      if (open <= limit) break;
      if (c.get() == fresh || c->closing || c->phase != Phase::waiting || (client && c->client != *client)) continue;
      close_locked(*c, counts.closed_crowded);
      --open;
    }
  }

  void connection_started(MHD_Connection* mc, void** socket_context) {
    auto c = std::make_shared<Conn>();
    if (const auto* i = MHD_get_connection_info(mc, MHD_CONNECTION_INFO_CONNECTION_FD)) c->fd = i->connect_fd;
    if (const auto* i = MHD_get_connection_info(mc, MHD_CONNECTION_INFO_CLIENT_ADDRESS)) c->client = address_text(i->client_addr);
    c->since_s = now_s();
    std::lock_guard lock(m);
    conns.push_back(c);
    *socket_context = new std::shared_ptr<Conn>(c);
    make_room_locked(c.get(), nullptr, limits.soft_connections);
    make_room_locked(c.get(), &c->client, limits.connections_per_client);
  }

  void connection_closed(void** socket_context) {
    auto* p = static_cast<std::shared_ptr<Conn>*>(*socket_context);
    if (!p) return;
    {
      std::lock_guard lock(m);
      conns.remove(*p);
    }
    delete p;
    *socket_context = nullptr;
  }

  static std::shared_ptr<Conn> conn_of(MHD_Connection* mc) {
    const auto* i = MHD_get_connection_info(mc, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    if (!i || !i->socket_context) return nullptr;
    return *static_cast<std::shared_ptr<Conn>*>(i->socket_context);
  }

  void set_phase(const std::shared_ptr<Conn>& c, Phase p, bool answered = false) {
    if (!c) return;
    std::lock_guard lock(m);
    c->phase = p;
    c->since_s = now_s();
    if (answered) ++c->served;
  }

  static MHD_Result queue(MHD_Connection* mc, const HttpResponse& r);
  MHD_Result answer(MHD_Connection* mc, RequestState& s);
  static std::size_t unaccounted_head_bytes(MHD_Connection* mc, const RequestState& s);
  MHD_Result stream(MHD_Connection* mc, const std::shared_ptr<Conn>& c, HttpResponse& r);

  // libmicrohttpd's callbacks (cls: this Impl).
  static void* on_uri(void* cls, const char* uri, MHD_Connection* mc);
  static MHD_Result on_request(void* cls, MHD_Connection* mc, const char* url, const char* method, const char* version,
                               const char* upload, std::size_t* upload_size, void** req_cls);
  static void on_completed(void* cls, MHD_Connection* mc, void** req_cls, MHD_RequestTerminationCode);
  static void on_connection(void* cls, MHD_Connection* mc, void** socket_context, MHD_ConnectionNotificationCode code);
  static void on_log(void* cls, const char* fmt, va_list ap);
};

namespace {

// A stream's state: the pending text and its slot, released when libmicrohttpd frees the response.
struct StreamState {
  HttpServer::Impl* impl;
  std::weak_ptr<Conn> conn;
  std::string client, pending;
  std::size_t offset = 0;
  std::function<std::optional<std::string>()> next;
};

ssize_t stream_read(void* cls, std::uint64_t, char* buf, std::size_t max) {
  auto* s = static_cast<StreamState*>(cls);
  if (auto c = s->conn.lock()) {
    std::lock_guard lock(s->impl->m);
    c->since_s = now_s();  // the client took what came before
  }
  while (s->offset >= s->pending.size()) {
    if (s->impl->stopping) return MHD_CONTENT_READER_END_OF_STREAM;
    auto more = s->next();
    if (!more) return MHD_CONTENT_READER_END_OF_STREAM;
    s->pending = std::move(*more);
    s->offset = 0;
  }
  const std::size_t n = std::min(max, s->pending.size() - s->offset);
  std::memcpy(buf, s->pending.data() + s->offset, n);
  s->offset += n;
  return static_cast<ssize_t>(n);
}

void stream_free(void* cls) {
  auto* s = static_cast<StreamState*>(cls);
  {
    std::lock_guard lock(s->impl->m);
    --s->impl->streams;
    if (--s->impl->streams_of[s->client] == 0) s->impl->streams_of.erase(s->client);
  }
  delete s;
}

void add_headers(MHD_Response* resp, const HttpResponse& r) {
  MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, r.content_type.c_str());
  for (const auto& [k, v] : r.headers) MHD_add_response_header(resp, k.c_str(), v.c_str());
}

HttpResponse plain_error(int status, const char* json_body) {
  HttpResponse r;
  r.status = status;
  r.body = json_body;
  return r;
}

}  // namespace

MHD_Result HttpServer::Impl::queue(MHD_Connection* mc, const HttpResponse& r) {
  MHD_Response* resp = nullptr;
  if (r.file) {
    const int fd = ::open(r.file->c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    struct stat st {};
    if (fd >= 0 && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
      resp = MHD_create_response_from_fd64(static_cast<std::uint64_t>(st.st_size), fd);
    } else {
      if (fd >= 0) ::close(fd);
      return queue(mc, plain_error(404, R"({"error":"the file could not be opened"})"));
    }
  } else {
    resp = MHD_create_response_from_buffer(r.body.size(), const_cast<char*>(r.body.data()), MHD_RESPMEM_MUST_COPY);
  }
  if (!resp) return MHD_NO;
  add_headers(resp, r);
  const MHD_Result q = MHD_queue_response(mc, static_cast<unsigned>(r.status), resp);
  MHD_destroy_response(resp);
  return q;
}

MHD_Result HttpServer::Impl::stream(MHD_Connection* mc, const std::shared_ptr<Conn>& c, HttpResponse& r) {
  const std::string client = c ? c->client : std::string("?");
  {
    std::lock_guard lock(m);
    if (streams >= limits.max_streams || streams_of[client] >= limits.streams_per_client) {
      if (streams_of[client] == 0) streams_of.erase(client);
      ++counts.refused_streams;
      HttpResponse busy = plain_error(503, "");
      busy.body = "{\"error\":\"too many open event streams (at most " + std::to_string(limits.max_streams) + " in all, " +
                  std::to_string(limits.streams_per_client) + " per client); close one and try again\"}";
      busy.headers.push_back({"Retry-After", "5"});
      return queue(mc, busy);
    }
    ++streams;
    ++streams_of[client];
  }
  auto* s = new StreamState{this, c, client, {}, 0, std::move(r.stream)};
  MHD_Response* resp = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 4096, &stream_read, s, &stream_free);
  if (!resp) {
    stream_free(s);
    return MHD_NO;
  }
  add_headers(resp, r);
  set_phase(c, Phase::streaming);
  const MHD_Result q = MHD_queue_response(mc, static_cast<unsigned>(r.status), resp);
  MHD_destroy_response(resp);
  return q;
}

// libmicrohttpd 0.9.75 hands a header value over only up to its first NUL byte, with no sign of the
// rest; its head size (request line to blank line) still counts every byte, so what it received and
// what the parsed head would take when written canonically differ by the bytes not handed over.
std::size_t HttpServer::Impl::unaccounted_head_bytes(MHD_Connection* mc, const RequestState& s) {
  const auto* info = MHD_get_connection_info(mc, MHD_CONNECTION_INFO_REQUEST_HEADER_SIZE);
  if (!info) return 0;
  std::size_t canonical = s.req.method.size() + 1 + s.raw_uri.size() + 1 + s.version.size() + 2 + 2;
  for (const auto& [key, value] : s.req.headers) canonical += key.size() + 2 + value.size() + 2;
  return info->header_size > canonical ? info->header_size - canonical : 0;
}

MHD_Result HttpServer::Impl::answer(MHD_Connection* mc, RequestState& s) {
  const auto c = conn_of(mc);
  set_phase(c, Phase::handling);
  HttpRequest& req = s.req;
  if (c) req.client = c->client;
  struct Collect {
    HttpPairs* out;
    bool* nul;
  };
  auto collect = [](void* cls, MHD_ValueKind, const char* key, std::size_t key_size, const char* value, std::size_t value_size) {
    auto* k = static_cast<Collect*>(cls);
    std::string v = value ? std::string(value, value_size) : std::string();
    if (std::memchr(key, 0, key_size) || v.find('\0') != std::string::npos) *k->nul = true;
    k->out->emplace_back(std::string(key, key_size), std::move(v));
    return MHD_YES;
  };
  Collect q{&req.query, &req.has_nul}, h{&req.headers, &req.has_nul};
  MHD_get_connection_values_n(mc, MHD_GET_ARGUMENT_KIND, collect, &q);
  MHD_get_connection_values_n(mc, MHD_HEADER_KIND, collect, &h);
  req.unaccounted_head_bytes = unaccounted_head_bytes(mc, s);
  HttpResponse r;
  try {
    r = handler(req);
  } catch (const std::exception& e) {
    spdlog::error("HTTP {} {}: {}", req.method, req.path.substr(0, 64), e.what());
    r = plain_error(500, R"({"error":"internal error"})");
  }
  if (r.stream) return stream(mc, c, r);
  return queue(mc, r);
}

// Called with the URI as sent, before libmicrohttpd decodes it; its result is the request's *req_cls.
void* HttpServer::Impl::on_uri(void*, const char* uri, MHD_Connection*) {
  auto* s = new RequestState;
  s->raw_uri = uri ? uri : "";
  return s;
}

MHD_Result HttpServer::Impl::on_request(void* cls, MHD_Connection* mc, const char* url, const char* method, const char* version,
                                        const char* upload, std::size_t* upload_size, void** req_cls) {
  auto* impl = static_cast<Impl*>(cls);
  auto* s = static_cast<RequestState*>(*req_cls);
  if (!s) *req_cls = s = new RequestState;
  if (!s->begun) {
    s->begun = true;
    s->version = version ? version : "";
    s->req.method = method ? method : "";
    s->req.path = url ? url : "";
    // libmicrohttpd decodes %00 in the path to a NUL that ends it ("/%00" reads as "/").
    if (const std::string path = s->raw_uri.substr(0, s->raw_uri.find('?'));
        path.find("%00") != std::string::npos || path.find('\0') != std::string::npos)
      s->req.has_nul = true;
    impl->set_phase(conn_of(mc), Phase::uploading);
    const char* len = MHD_lookup_connection_value(mc, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
    if (len && std::strtoull(len, nullptr, 10) > impl->limits.max_body_bytes) {
      s->answered = true;  // before the body: libmicrohttpd reads none of it and closes after the answer
      return queue(mc, plain_error(413, R"({"error":"request body larger than the limit"})"));
    }
    return MHD_YES;
  }
  if (*upload_size) {
    // libmicrohttpd answers only once a body is whole: beyond the limit (a chunked body has no
    // length to refuse up front) the rest is read and dropped, within body_timeout_s.
    if (s->req.body.size() + *upload_size > impl->limits.max_body_bytes) s->refused = true;
    if (!s->refused) s->req.body.append(upload, *upload_size);
    *upload_size = 0;
    return MHD_YES;
  }
  if (s->answered) return MHD_YES;
  if (s->refused) return queue(mc, plain_error(413, R"({"error":"request body larger than the limit"})"));
  return impl->answer(mc, *s);
}

void HttpServer::Impl::on_completed(void* cls, MHD_Connection* mc, void** req_cls, MHD_RequestTerminationCode) {
  delete static_cast<RequestState*>(*req_cls);
  *req_cls = nullptr;
  static_cast<Impl*>(cls)->set_phase(conn_of(mc), Phase::waiting, true);
}

void HttpServer::Impl::on_connection(void* cls, MHD_Connection* mc, void** socket_context, MHD_ConnectionNotificationCode code) {
  auto* impl = static_cast<Impl*>(cls);
  if (code == MHD_CONNECTION_NOTIFY_STARTED) impl->connection_started(mc, socket_context);
  else impl->connection_closed(socket_context);
}

void HttpServer::Impl::on_log(void*, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  std::string s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  spdlog::debug("HTTP server: {}", s);
}

namespace {

// The address to listen on; InputError when `host` is not an address of this machine.
sockaddr_storage listen_address(const std::string& host, const std::string& port_text, bool& v6) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV | AI_PASSIVE;
  addrinfo* ai = nullptr;
  if (getaddrinfo(host.c_str(), port_text.c_str(), &hints, &ai) != 0 || !ai)
    throw brdf::InputError("cannot listen on " + host + ":" + port_text + " (not an address of this machine)");
  sockaddr_storage addr{};
  std::memcpy(&addr, ai->ai_addr, ai->ai_addrlen);
  v6 = ai->ai_family == AF_INET6;
  freeaddrinfo(ai);
  return addr;
}

}  // namespace

HttpServer::HttpServer(const std::string& host, int port, HttpLimits limits, Handler handler) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.limits = limits;
  m.handler = std::move(handler);
  const std::string port_text = std::to_string(port);
  bool v6 = false;
  sockaddr_storage addr = listen_address(host, port_text, v6);
  const unsigned flags = MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_POLL | MHD_USE_ERROR_LOG |
                         (v6 ? MHD_USE_IPv6 : 0);
  m.daemon = MHD_start_daemon(
      flags, static_cast<std::uint16_t>(port), nullptr, nullptr, &Impl::on_request, &m,
      MHD_OPTION_SOCK_ADDR, reinterpret_cast<sockaddr*>(&addr), MHD_OPTION_CONNECTION_LIMIT, limits.max_connections,
      MHD_OPTION_LISTEN_BACKLOG_SIZE, limits.listen_backlog, MHD_OPTION_CONNECTION_TIMEOUT, 60u, MHD_OPTION_THREAD_STACK_SIZE, static_cast<std::size_t>(1 << 20),
      MHD_OPTION_STRICT_FOR_CLIENT, 1, MHD_OPTION_NOTIFY_COMPLETED, &Impl::on_completed, &m,
      MHD_OPTION_NOTIFY_CONNECTION, &Impl::on_connection, &m, MHD_OPTION_EXTERNAL_LOGGER, &Impl::on_log,
      nullptr, MHD_OPTION_URI_LOG_CALLBACK, &Impl::on_uri, nullptr, MHD_OPTION_END);
  if (!m.daemon) {
    const std::string holder = port ? port_holder(port) : std::string();
    throw brdf::InputError("cannot listen on " + host + ":" + port_text +
                           (holder.empty() ? " (in use by another server, or not an address of this machine)" : ": in use by " + holder));
  }
  const auto* info = MHD_get_daemon_info(m.daemon, MHD_DAEMON_INFO_BIND_PORT);
  m.port = info ? info->port : port;
  m.watchdog = std::thread([&m] { m.watch(); });
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::port() const { return impl_->port; }

HttpServer::Counts HttpServer::counts() const {
  std::lock_guard lock(impl_->m);
  Counts c = impl_->counts;
  c.connections = static_cast<unsigned>(impl_->conns.size());
  c.streams = impl_->streams;
  return c;
}

void HttpServer::stop() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  m.cv.notify_all();
  if (m.watchdog.joinable()) m.watchdog.join();
  if (m.daemon) MHD_stop_daemon(m.daemon);
  m.daemon = nullptr;
}

}  // namespace gantry::daemon
