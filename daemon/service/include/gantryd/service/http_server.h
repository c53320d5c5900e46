#pragma once
// An HTTP/1.1 server (GNU libmicrohttpd, one thread per connection) whose admission cannot be
// starved: a request that needs a few milliseconds (an e-stop, a status) always gets a connection and
// a thread, whatever other clients hold open. What holds a connection is bounded:
//   - a connection that has not sent a whole request head within header_timeout_s, or a body within
//     body_timeout_s, is closed (slow headers and bodies);
//   - a keep-alive connection idle for idle_timeout_s is closed;
//   - when the connections in all pass soft_connections, or one client's pass
//     connections_per_client, the oldest connections of that kind that are waiting for a request
//     (idle or slow) are closed to make room; running handlers and streams are never closed;
//   - streams are limited in all and per client (503 beyond); one whose client reads nothing for
//     stream_stall_s is closed;
//   - bodies are limited after decoding, whatever the transfer encoding (413, the rest unread);
//   - max_connections is the hard limit (refused at accept); the listen backlog is sized for it.
// The port is bound exclusively (SO_REUSEADDR only, never SO_REUSEPORT): a second server on the
// same address and port fails to start. Pipelined requests are answered in order.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gantry::daemon {

struct HttpLimits {
  std::size_t max_body_bytes = 64 * 1024;  // decoded request body
  unsigned max_connections = 512;          // hard limit, refused at accept
  unsigned soft_connections = 384;         // beyond, waiting connections are closed, oldest first
  unsigned connections_per_client = 256;   // the same for one client address
  unsigned max_streams = 32;               // open streams in all (503 beyond)
  unsigned streams_per_client = 16;
  double header_timeout_s = 5;             // from accept (or the last response) to a whole request head
  double body_timeout_s = 10;              // from the request head to the end of its body
  double idle_timeout_s = 15;              // a keep-alive connection between requests
  double stream_stall_s = 30;              // a stream whose client has read nothing for this long
  unsigned listen_backlog = 511;
};

using HttpPairs = std::vector<std::pair<std::string, std::string>>;

struct HttpRequest {
  std::string method, path;  // the path percent-decoded, any bytes
  HttpPairs query;           // decoded, in order; a key without '=' has an empty value
  HttpPairs headers;         // in order, names as sent
  std::string body;
  std::string client;        // the peer's address
  bool has_nul = false;      // the path, a header or a query value held a NUL byte
  // Bytes of the request head (request line to blank line) beyond "METHOD URI VERSION\r\n", each
  // header as "Name: value\r\n" and "\r\n": a value libmicrohttpd cut at a NUL byte, or whitespace
  // around a value. 0 for a canonical head (one written with bare LF or "Name:value" counts 0 too).
  std::size_t unaccounted_head_bytes = 0;
  const std::string* param(const std::string& key) const;   // the first value of a query key
  std::vector<std::string> header_values(const std::string& name) const;  // case-insensitive name
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  HttpPairs headers;
  std::optional<std::filesystem::path> file;  // sent from the file instead of body (opened by the server)
  // A stream (chunked, no length): called on the connection's own thread until it returns nullopt;
  // it may block for up to about a second waiting for something to send.
  std::function<std::optional<std::string>()> stream;
};

class HttpServer {
 public:
  using Handler = std::function<HttpResponse(const HttpRequest&)>;
  // Binds host:port (an IPv4 or IPv6 address or a name; port 0: any free port) and serves at once.
  // InputError naming the address when it cannot bind, and the process that holds the port when
  // /proc tells.
  HttpServer(const std::string& host, int port, HttpLimits limits, Handler handler);
  ~HttpServer();  // stop()
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;
  int port() const;
  void stop();  // closes every connection, streams included, and joins their threads

  struct Counts {
    unsigned connections, streams, closed_slow, closed_idle, closed_crowded, refused_streams;
  };
  Counts counts() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gantry::daemon
