#include "gantryd/service/http_api.h"

#include <arpa/inet.h>

#include <regex>
#include <set>
#include <string_view>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "base/input_file.h"
#include "gantryd/service/console_files.h"
#include "gantryd/service/history.h"

namespace gantry::daemon {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxJsonDepthBody = 16;

// Any bytes a client sent may end up in a message: invalid UTF-8 is replaced, never thrown on.
std::string dump_safe(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

HttpResponse reply(int status, const nlohmann::json& j) {
  HttpResponse r;
  r.status = status;
  r.body = dump_safe(j);
  return r;
}

HttpResponse error(int status, const std::string& message, const std::string& field = {}) {
  nlohmann::json j = {{"error", message}};
  if (!field.empty()) j["field"] = field;
  return reply(status, j);
}

bool equal_time_constant(const std::string& a, const std::string& b) {
  unsigned char d = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i % (b.size() ? b.size() : 1)]);
  return d == 0;
}

// A POST's JSON body (400 naming "(body)" when it is missing or not JSON); `wanted` says what it must hold.
nlohmann::json json_body(const HttpRequest& req, const std::string& wanted) {
  if (req.body.empty()) throw ServiceError(400, "request body: " + wanted + " is required", "(body)");
  try {
    return brdf::parse_json_input(req.body, "request body", kMaxJsonDepthBody);
  } catch (const brdf::InputError& e) {
    throw ServiceError(400, e.what(), "(body)");
  }
}

// A POST without a body of its own: nothing, or an empty JSON object.
void expect_empty_body(const HttpRequest& req) {
  if (req.body.empty()) return;
  const nlohmann::json j = brdf::parse_json_input(req.body, "request body", kMaxJsonDepthBody);
  if (!j.is_object()) throw ServiceError(400, "request body: not a JSON object", "(body)");
  if (!j.empty()) throw ServiceError(400, j.begin().key() + ": unknown field", j.begin().key());
}

std::string content_type(const fs::path& p) {
  const std::string e = p.extension().string();
  if (e == ".json") return "application/json";
  if (e == ".jsonl") return "application/x-ndjson";
  if (e == ".png") return "image/png";
  if (e == ".pgm") return "image/x-portable-graymap";
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".csv") return "text/csv; charset=utf-8";
  if (e == ".js") return "text/javascript; charset=utf-8";
  if (e == ".css") return "text/css; charset=utf-8";
  return "application/octet-stream";
}

// The console's page and its scripts: no data in them, so served without the token (a browser cannot
// send one with a page load); every call they make is an API call under the token rules. A policy
// keeps the page to this origin's scripts and styles.
std::optional<HttpResponse> console_file(const HttpRequest& req) {
  constexpr std::string_view kPrefix = "/console/";
  std::string_view name;
  if (req.has_nul) return std::nullopt;
  if (req.path == "/") name = "index.html";
  else if (std::string_view(req.path).substr(0, kPrefix.size()) == kPrefix) name = std::string_view(req.path).substr(kPrefix.size());
  else return std::nullopt;
  for (const ConsoleFile& f : console_files()) {
    if (f.name != name) continue;
    if (req.method != "GET") return error(405, "method " + req.method.substr(0, 16) + " not allowed on " + req.path.substr(0, 128));
    HttpResponse r;
    r.body.assign(reinterpret_cast<const char*>(f.data), f.size);
    r.content_type = content_type(fs::path(std::string(name)));
    r.headers.push_back({"Content-Security-Policy",
                         "default-src 'self'; img-src 'self' blob: data:; object-src 'none'; base-uri 'none'; frame-ancestors 'none'"});
    r.headers.push_back({"X-Content-Type-Options", "nosniff"});
    r.headers.push_back({"Cache-Control", "no-cache"});
    return r;
  }
  return std::nullopt;
}

HistoryQuery history_query(const HttpRequest& req) {
  static const std::set<std::string> known = {"name", "status", "since", "until", "limit", "qc_verdict"};
  for (const auto& [k, v] : req.query)
    if (!known.count(k)) throw ServiceError(400, k + ": unknown query parameter (name, status, since, until, limit, qc_verdict)", k);
  HistoryQuery q;
  if (req.param("name")) q.name = *req.param("name");
  if (req.param("status")) {
    const std::string& name = *req.param("status");
    q.status = stored_state_from_name(name);
    if (!q.status)
      throw ServiceError(400, "status: \"" + name.substr(0, 32) + "\" is no status a scan has in history (one of: " +
                                  stored_state_names() + ")", "status");
  }
  if (req.param("qc_verdict")) {
    q.qc_verdict = *req.param("qc_verdict");
    if (*q.qc_verdict != "pass" && *q.qc_verdict != "fail" && *q.qc_verdict != "undecided")
      throw ServiceError(400, "qc_verdict: \"" + q.qc_verdict->substr(0, 32) + "\" is not pass, fail or undecided", "qc_verdict");
  }
  for (const char* k : {"since", "until"})
    if (const std::string* p = req.param(k)) {
      const std::string& v = *p;
      if (!valid_iso_time(v)) throw ServiceError(400, std::string(k) + ": \"" + v.substr(0, 32) + "\" is not YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ", k);
      (std::string(k) == "since" ? q.since : q.until) = v;
    }
  if (const std::string* p = req.param("limit")) {
    const std::string& v = *p;
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || n < 1 || n > 10000) throw ServiceError(400, "limit: \"" + v.substr(0, 16) + "\" outside [1, 10000]", "limit");
    q.limit = static_cast<int>(n);
  }
  return q;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  in_addr a4{};
  if (inet_pton(AF_INET, host.c_str(), &a4) == 1) return (ntohl(a4.s_addr) >> 24) == 127;
  in6_addr a6{};
  if (inet_pton(AF_INET6, host.c_str(), &a6) == 1) return IN6_IS_ADDR_LOOPBACK(&a6);
  return host == "localhost";
}

std::pair<std::string, int> parse_listen(const std::string& s) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0) throw brdf::InputError("listen \"" + s + "\": expected HOST:PORT, e.g. 127.0.0.1:8750");
  std::string host = s.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string port = s.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end || p < 0 || p > 65535) throw brdf::InputError("listen \"" + s + "\": port \"" + port + "\" outside [0, 65535]");
  return {host, static_cast<int>(p)};
}

struct ApiServer::Impl {
  std::atomic<Service*> attached{nullptr};
  ApiOptions o;
  std::optional<std::string> token;
  std::unique_ptr<HttpServer> server;
  std::atomic<bool> stopping{false};

  struct Route {
    const char* method;
    std::regex pattern;
    std::function<HttpResponse(const HttpRequest&, const std::smatch&)> run;
  };
  std::vector<Route> table;

  explicit Impl(ApiOptions opts) : o(std::move(opts)) {}

  // The service once attached; until then every call but a refusal waits for the gantry to connect.
  Service& service() const {
    Service* s = attached.load();
    if (!s) throw ServiceError(503, "gantryd is starting (connecting the devices, homing when asked); try again in a moment");
    return *s;
  }

  // Runs a handler, mapping refusals to their status.
  template <class F>
  HttpResponse guard(F&& f) {
    try {
      return f();
    } catch (const ServiceError& e) {
      if (e.http_status() == 202) return reply(202, {{"state", "computing"}, {"note", e.what()}});
      return error(e.http_status(), e.what(), e.field());
    } catch (const RequestError& e) {
      return error(400, e.what(), e.field());
    } catch (const brdf::InputError& e) {
      return error(400, e.what());
    } catch (const std::exception& e) {
      spdlog::error("API: {}", e.what());
      return error(500, e.what());
    }
  }

  // Exactly one Authorization header whose value is exactly "Bearer TOKEN".
  std::optional<HttpResponse> refuse_unauthorised(const HttpRequest& req) const {
    if (!token) return std::nullopt;
    const auto h = req.header_values("Authorization");
    const bool whole = !req.has_nul && req.unaccounted_head_bytes == 0;
    if (h.size() == 1 && whole && h[0].rfind("Bearer ", 0) == 0 && equal_time_constant(h[0].substr(7), *token)) return std::nullopt;
    HttpResponse r = error(401, h.empty()       ? "a bearer token is required (Authorization: Bearer TOKEN)"
                                : h.size() > 1 ? "more than one Authorization header"
                                : !whole       ? "the request head holds " + std::to_string(req.unaccounted_head_bytes) +
                                                     " bytes the server cannot read (a NUL byte, or spaces around a header value); "
                                                     "send each header as 'Name: value'"
                                               : "wrong bearer token");
    r.headers.push_back({"WWW-Authenticate", "Bearer"});
    return r;
  }

  HttpResponse handle(const HttpRequest& req) {
    if (auto r = console_file(req)) return *r;
    if (auto r = refuse_unauthorised(req)) return *r;
    bool path_known = false;
    for (const auto& route : table) {
      std::smatch m;
      if (!std::regex_match(req.path, m, route.pattern)) continue;
      path_known = true;
      if (req.method != route.method) continue;
      return guard([&] { return route.run(req, m); });
    }
    if (path_known) return error(405, "method " + req.method.substr(0, 16) + " not allowed on " + req.path.substr(0, 128));
    return error(404, "no such endpoint: " + req.method.substr(0, 16) + " " + req.path.substr(0, 128));
  }

  void add(const char* method, const std::string& pattern, std::function<HttpResponse(const HttpRequest&, const std::smatch&)> f) {
    table.push_back({method, std::regex(pattern), std::move(f)});
  }

  void routes() {
    const std::string api = "/api/v1";
    add("GET", api + "/status", [this](const HttpRequest&, const std::smatch&) { return reply(200, service().status()); });
    add("POST", api + "/scans", [this](const HttpRequest& req, const std::smatch&) {
      return reply(202, service().submit(json_body(req, "a JSON object with at least \"name\"")));
    });
    auto history = [this](const HttpRequest& req, const std::smatch&) { return reply(200, service().history(history_query(req))); };
    add("GET", api + "/scans", history);
    add("GET", api + "/history", history);
    add("GET", api + R"(/scans/([^/]+))", [this](const HttpRequest&, const std::smatch& m) { return reply(200, service().scan(m[1])); });
    add("POST", api + R"(/scans/([^/]+)/cancel)", [this](const HttpRequest& req, const std::smatch& m) {
      expect_empty_body(req);
      return reply(200, service().cancel(m[1]));
    });
    add("POST", api + R"(/scans/([^/]+)/resume)", [this](const HttpRequest& req, const std::smatch& m) {
      expect_empty_body(req);
      return reply(202, service().resume_scan(m[1]));
    });
    add("GET", api + R"(/scans/([^/]+)/files)", [this](const HttpRequest&, const std::smatch& m) {
      return reply(200, {{"scan", m[1]}, {"files", service().files(m[1])}});
    });
    add("GET", api + R"(/scans/([^/]+)/files/(.+))", [this](const HttpRequest&, const std::smatch& m) {
      HttpResponse r;
      r.file = service().file(m[1], m[2]);
      r.content_type = content_type(*r.file);
      // A scan's page (qc-report.html) shows, never runs: no scripts, no requests, its own origin.
      r.headers.push_back({"Content-Security-Policy", "default-src 'none'; style-src 'unsafe-inline'; img-src data:; sandbox"});
      r.headers.push_back({"X-Content-Type-Options", "nosniff"});
      return r;
    });
    struct Control {
      const char* path;
      nlohmann::json (Service::*call)();
    };
    for (const Control c : {Control{"/pause", &Service::pause}, Control{"/resume", &Service::resume}, Control{"/abort", &Service::abort},
                            Control{"/estop", &Service::estop}, Control{"/reset", &Service::reset}, Control{"/home", &Service::home}}) {
      add("POST", api + c.path, [this, c](const HttpRequest& req, const std::smatch&) {
        if (std::string(c.path) != "/estop") expect_empty_body(req);  // an e-stop is never refused
        return reply(200, (service().*c.call)());
      });
    }
    add("GET", api + "/references", [this](const HttpRequest&, const std::smatch&) { return reply(200, service().references()); });
    add("POST", api + "/references", [this](const HttpRequest& req, const std::smatch&) {
      return reply(201, service().name_reference(json_body(req, "{\"name\", \"scan\"}")));
    });
    add("POST", api + R"(/references/([^/]+)/remove)", [this](const HttpRequest& req, const std::smatch& m) {
      expect_empty_body(req);
      return reply(200, service().remove_reference(m[1]));
    });
    add("GET", api + "/budget", [this](const HttpRequest&, const std::smatch&) { return reply(200, service().budget()); });
    add("GET", api + "/budget.png", [this](const HttpRequest&, const std::smatch&) {
      HttpResponse r;
      r.file = service().budget_png();
      r.content_type = "image/png";
      return r;
    });
    add("GET", api + "/events", [this](const HttpRequest& req, const std::smatch&) { return events(req); });
  }

  // Server-sent events: "id: SEQ", "event: TYPE", "data: JSON"; a comment line every second keeps the
  // stream alive and notices a client that left. ?scan=ID keeps one scan's events; ?after=SEQ replays.
  HttpResponse events(const HttpRequest& req) {
    for (const auto& [k, v] : req.query)
      if (k != "scan" && k != "after") throw ServiceError(400, k + ": unknown query parameter (scan, after)", k);
    std::optional<std::string> scan;
    if (const std::string* s = req.param("scan")) {
      scan = *s;
      if (!Service::valid_id(*scan)) throw ServiceError(404, "unknown scan id", "scan");
    }
    std::uint64_t after = service().events().last_seq();
    if (const std::string* v = req.param("after")) {
      char* end = nullptr;
      const unsigned long long a = std::strtoull(v->c_str(), &end, 10);
      if (v->empty() || *end || !std::isdigit(static_cast<unsigned char>((*v)[0])) || v->size() > 20)
        throw ServiceError(400, "after: \"" + v->substr(0, 20) + "\" is not an event number", "after");
      after = a;
    }
    HttpResponse res;
    res.content_type = "text/event-stream";
    res.headers.push_back({"Cache-Control", "no-cache"});
    res.stream = [this, scan, after]() mutable -> std::optional<std::string> {
      if (stopping || service().events().closed()) return std::nullopt;
      std::uint64_t missed = 0;
      const auto evs = service().events().wait_after(after, 1.0, &missed);
      std::string out;
      if (missed) out += ": " + std::to_string(missed) + " events missed\n\n";
      for (const auto& e : evs) {
        after = e.seq;
        if (scan && e.data.value("scan", nlohmann::json()) != *scan) continue;
        out += "id: " + std::to_string(e.seq) + "\nevent: " + e.type + "\ndata: " + dump_safe(e.data) + "\n\n";
      }
      if (out.empty()) out = ": keep-alive\n\n";
      return out;
    };
    return res;
  }
};

ApiServer::ApiServer(ApiOptions o) : impl_(std::make_unique<Impl>(std::move(o))) {
  Impl& m = *impl_;
  if (m.o.token_file) m.token = read_token_file(*m.o.token_file);
  if (!is_loopback_host(m.o.host) && !m.token)
    throw brdf::InputError("listen " + m.o.host + ": an address outside loopback needs --token-file (a bearer token only the service user can read)");
  m.routes();
  HttpLimits limits = m.o.limits;
  limits.max_body_bytes = m.o.max_body_bytes;
  m.server = std::make_unique<HttpServer>(m.o.host, m.o.port, limits, [&m](const HttpRequest& req) { return m.handle(req); });
}

ApiServer::~ApiServer() { stop(); }

void ApiServer::attach(Service& service) { impl_->attached = &service; }

int ApiServer::port() const { return impl_->server ? impl_->server->port() : 0; }

void ApiServer::stop() {
  if (!impl_) return;
  impl_->stopping = true;
  if (impl_->server) impl_->server->stop();
}

}  // namespace gantry::daemon
