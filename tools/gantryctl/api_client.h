#pragma once
// gantryctl's side of the HTTP API: one request, its JSON answer, and the exit code a refusal maps
// to (docs/cli.md):
//   0 success   1 failure (service unreachable, 5xx, the scan failed)   2 bad usage or a refused request
//   (400, 404, 413)   3 wrong state (409: nothing to pause, queue full 429)   4 not authorised (401)
//   5 the scan ended stopped, aborted or interrupted (resumable)   130 Ctrl-C while following a scan
//   (the shell's code for SIGINT; the scan goes on)
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace gantryctl {

enum Exit { kOk = 0, kFailure = 1, kRefused = 2, kConflict = 3, kUnauthorised = 4, kStopped = 5, kInterrupted = 130 };
// `gantryctl qc` (../shared/docs/interfaces.md): the verdict is the exit code, and every error is 1 or 2
// (a refusal of any kind 2, anything else 1).
enum QcExit { kQcPass = 0, kQcFail = 3, kQcUndecided = 4 };

// A failed call: the message for stderr and the exit code.
class CallError : public std::runtime_error {
 public:
  CallError(int exit_code, const std::string& message) : std::runtime_error(message), code_(exit_code) {}
  int exit_code() const { return code_; }

 private:
  int code_;
};

struct Endpoint {
  std::string url = "http://127.0.0.1:8750";  // --url, $GANTRY_URL
  std::optional<std::string> token;           // from --token-file, $GANTRY_TOKEN_FILE
  double timeout_s = 30;
};

class ApiClient {
 public:
  explicit ApiClient(Endpoint e);
  ~ApiClient();
  nlohmann::json get(const std::string& path);
  nlohmann::json post(const std::string& path, const nlohmann::json& body = nlohmann::json::object());
  // A file's bytes.
  std::string get_bytes(const std::string& path);
  // Server-sent events: calls on_event(type, data, seq) for each until it returns false or the stream
  // ends. False when the stream could not be opened or broke.
  bool follow(const std::string& path,
              const std::function<bool(const std::string&, const nlohmann::json&, std::uint64_t)>& on_event);
  const Endpoint& endpoint() const { return e_; }

 private:
  struct Impl;
  Endpoint e_;
  std::unique_ptr<Impl> impl_;
};

// "a%20b" for a query value.
std::string url_encode(const std::string& s);

}  // namespace gantryctl
