#pragma once
// The service's HTTP/JSON API (docs/api.md), on HttpServer (http_server.h: an e-stop or a status always
// gets through, whatever streams and slow or idle clients hold; the port is exclusive). Bound to 127.0.0.1 by default; any
// address outside 127.0.0.0/8 and ::1 needs a bearer token (read from a file only its owner can read),
// and every request without it gets 401. With a token file on loopback, the token is required too.
// Bodies are JSON objects of at most max_body_bytes (413 beyond); errors are
// {"error": "...", "field": "..."} with 400 (bad field), 401, 404 (unknown scan or file), 409 (wrong
// state), 413, 429 (queue full). Paths never reach the file system: a scan id must match
// Service::valid_id and a file name must be one of the scan folder's listing.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "gantryd/formats/token_file.h"
#include "gantryd/service/http_server.h"
#include "gantryd/service/service.h"

namespace gantry::daemon {

struct ApiOptions {
  std::string host = "127.0.0.1";
  int port = 8750;                                 // 0: any free port (port() tells which)
  std::optional<std::filesystem::path> token_file;
  std::size_t max_body_bytes = 64 * 1024;
  HttpLimits limits;                               // connections, streams, timeouts (max_body_bytes wins)
};

class ApiServer {
 public:
  // Checks the options (InputError: a non-loopback host without a token, a token file others can
  // read, an address it cannot bind, naming the holder) and serves at once: 503 until attach(), so
  // that a second daemon is refused before it touches the gantry.
  explicit ApiServer(ApiOptions o);
  void attach(Service& service);  // the service outlives the server, or stop() comes first
  ~ApiServer();
  int port() const;
  void stop();   // ends every connection, event streams included, and joins

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

bool is_loopback_host(const std::string& host);
// "HOST:PORT" (HOST an IPv4 address or name, or [v6]); InputError naming the value.
std::pair<std::string, int> parse_listen(const std::string& s);

}  // namespace gantry::daemon
