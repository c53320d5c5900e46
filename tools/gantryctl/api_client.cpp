#include "api_client.h"

#include <httplib.h>

namespace gantryctl {
namespace {

int exit_for(int status) {
  if (status == 401) return kUnauthorised;
  if (status == 409 || status == 429) return kConflict;
  if (status >= 400 && status < 500) return kRefused;
  return kFailure;
}

// No answer at all: where gantryctl looked, and what to check.
[[noreturn]] void unanswered(const httplib::Result& r, const std::string& what, const std::string& url) {
  const httplib::Error e = r.error();
  std::string m = what + ": no answer from " + url + " (" + httplib::to_string(e) + ")";
  if (e == httplib::Error::Connection || e == httplib::Error::ConnectionTimeout)
    m += "; is gantryd running there? Start it with `gantryd --config FILE` (or `systemctl start gantryd`), or name its address with --url or $GANTRY_URL";
  else if (e == httplib::Error::Read)
    m += "; the service took longer than the client's timeout, or closed the connection";
  throw CallError(kFailure, m);
}

nlohmann::json parse(const httplib::Result& r, const std::string& what, const std::string& url) {
  if (!r) unanswered(r, what, url);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(r->body);
  } catch (const nlohmann::json::exception&) {
    if (r->status >= 400) throw CallError(exit_for(r->status), what + ": HTTP " + std::to_string(r->status));
    throw CallError(kFailure, what + ": the answer is not JSON");
  }
  if (r->status >= 400) {
    std::string m = j.is_object() && j.contains("error") && j["error"].is_string() ? j["error"].get<std::string>() : r->body.substr(0, 200);
    throw CallError(exit_for(r->status), m);
  }
  return j;
}

}  // namespace

struct ApiClient::Impl {
  httplib::Client cli;
  explicit Impl(const std::string& url) : cli(url) {}
};

ApiClient::ApiClient(Endpoint e) : e_(std::move(e)) {
  if (e_.url.rfind("http://", 0) != 0) throw CallError(kRefused, "--url " + e_.url + ": expected http://HOST:PORT");
  // "http://host:8750/" is the same service; a path beyond it is not one gantryd serves.
  while (e_.url.size() > 7 && e_.url.back() == '/') e_.url.pop_back();
  if (e_.url.find('/', 7) != std::string::npos)
    throw CallError(kRefused, "--url " + e_.url + ": gantryd serves its API at the root; expected http://HOST:PORT, no path");
  impl_ = std::make_unique<Impl>(e_.url);
  if (!impl_->cli.is_valid()) throw CallError(kRefused, "--url " + e_.url + ": not a URL of the service");
  impl_->cli.set_connection_timeout(5, 0);
  const auto t = static_cast<time_t>(e_.timeout_s);
  impl_->cli.set_read_timeout(t, 0);
  impl_->cli.set_write_timeout(t, 0);
  if (e_.token) impl_->cli.set_bearer_token_auth(*e_.token);
}

ApiClient::~ApiClient() = default;

nlohmann::json ApiClient::get(const std::string& path) { return parse(impl_->cli.Get(path), "GET " + path, e_.url); }

nlohmann::json ApiClient::post(const std::string& path, const nlohmann::json& body) {
  return parse(impl_->cli.Post(path, body.dump(), "application/json"), "POST " + path, e_.url);
}

std::string ApiClient::get_bytes(const std::string& path) {
  auto r = impl_->cli.Get(path);
  if (!r || r->status >= 400) parse(r, "GET " + path, e_.url);
  return r->body;
}

bool ApiClient::follow(const std::string& path,
                       const std::function<bool(const std::string&, const nlohmann::json&, std::uint64_t)>& on_event) {
  httplib::Client c(e_.url);
  c.set_connection_timeout(5, 0);
  c.set_read_timeout(10, 0);  // the service sends a keep-alive every second
  if (e_.token) c.set_bearer_token_auth(*e_.token);
  std::string buf;
  bool stop = false;
  int status = 0;
  auto r = c.Get(
      path, httplib::Headers{},
      [&](const httplib::Response& res) {
        status = res.status;
        return res.status == 200;
      },
      [&](const char* data, std::size_t len) {
        buf.append(data, len);
        std::size_t end;
        while ((end = buf.find("\n\n")) != std::string::npos) {
          const std::string frame = buf.substr(0, end);
          buf.erase(0, end + 2);
          std::string type, data_line;
          std::uint64_t seq = 0;
          std::size_t pos = 0;
          while (pos <= frame.size()) {
            const std::size_t nl = std::min(frame.find('\n', pos), frame.size());
            const std::string line = frame.substr(pos, nl - pos);
            if (line.rfind("event: ", 0) == 0) type = line.substr(7);
            if (line.rfind("id: ", 0) == 0) seq = std::strtoull(line.c_str() + 4, nullptr, 10);
            if (line.rfind("data: ", 0) == 0) data_line += line.substr(6);
            pos = nl + 1;
          }
          if (type.empty() || data_line.empty()) continue;
          nlohmann::json j;
          try {
            j = nlohmann::json::parse(data_line);
          } catch (const nlohmann::json::exception&) {
            continue;
          }
          if (!on_event(type, j, seq)) {
            stop = true;
            return false;
          }
        }
        return buf.size() < (1u << 20);
      });
  if (status == 401) throw CallError(kUnauthorised, "GET " + path + ": not authorised");
  return stop || (r && r->status == 200);
}

std::string url_encode(const std::string& s) {
  std::string out;
  for (const unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') out += static_cast<char>(c);
    else {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", c);
      out += b;
    }
  }
  return out;
}

}  // namespace gantryctl
