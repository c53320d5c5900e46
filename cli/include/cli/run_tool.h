#pragma once
// The shared main() of the command-line tools (brdf, gantryd): subcommands registered by name, parsed with CLI11,
// errors mapped to the exit codes of ../shared/docs/interfaces.md (0 success, 2 bad usage or input,
// 1 other failures), with the tool and subcommand in the message.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "base/error.h"

namespace cli {

// A number option that must be finite and within [lo, hi] (CLI11's own checks let NaN through).
inline CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
          return "value " + s + " is not a finite number within [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
        if (std::fpclassify(v) == FP_SUBNORMAL) return "value " + s + " is below the smallest normal double (2.2e-308)";
        return {};
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}
// ... and above 0.
inline CLI::Validator finite_positive() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0)) return "value " + s + " is not a finite number above 0";
        if (std::fpclassify(v) == FP_SUBNORMAL) return "value " + s + " is below the smallest normal double (2.2e-308)";
        return {};
      },
      "FINITE > 0");
}

// Every value as a person means it (added to each option that takes one by strict_values): an empty
// value is an error, not "not given"; a whole number is decimal, without leading zeros or a sign its
// type cannot have, within 64 bits (CLI11 reads 017 as octal 15 and 0x10 as 16, and wraps -1 to
// 2^64 - 1 for an unsigned option).
inline CLI::Validator plain_value(const std::string& type) {
  return CLI::Validator(
      [type](std::string& s) -> std::string {
        if (s.empty()) return "an empty value (leave the option out for its default)";
        if (type != "INT" && type != "UINT") return {};
        const bool negative = s[0] == '-';
        const std::string digits = negative ? s.substr(1) : s;
        const bool decimal = !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos &&
                             (digits == "0" || digits[0] != '0');
        if (!decimal || (negative && type == "UINT")) return "value " + s + " is not a whole number in decimal" + (type == "UINT" ? " >= 0" : "");
        const std::string max = type == "UINT" ? "18446744073709551615" : negative ? "9223372036854775808" : "9223372036854775807";
        if (digits.size() > max.size() || (digits.size() == max.size() && digits > max)) return "value " + s + " is out of range";
        return {};
      },
      "", "plain value");
}

inline void strict_values(CLI::App& app) {
  for (CLI::Option* o : app.get_options())
    if (o->get_type_size() > 0) {
      const std::string t = o->get_type_name();
      o->check(plain_value(t.substr(0, t.find(':'))));
    }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) strict_values(*sub);
}

// Parses the command line; the exit code to return at once (help printed: 0; bad usage: 2), or
// nothing when the command should run.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  strict_values(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return std::nullopt;
}

struct Subcommand {
  const char* name;
  const char* help;
  std::function<std::function<int()>(CLI::App&)> add;  // registers options, returns the action
};

// Every tool's log line (spdlog): local date and time with its UTC offset, the level, the program.
inline constexpr const char* kLogPattern = "%Y-%m-%d %H:%M:%S.%e %z %^%l%$ %n: %v";

// What a tool adds to the shared main(): options of its own before the subcommand (gantryctl's
// --url), and its own exit codes for the errors it knows (nullopt: the shared mapping below).
struct ToolHooks {
  std::function<void(CLI::App&)> options;
  // The tool's logger in place of the one below (gantryd's to the journal under systemd), or null.
  std::function<std::shared_ptr<spdlog::logger>(const char* tool)> logger;
  std::function<std::optional<int>(const std::exception& e, const std::string& who)> exit_code;
};

// `root`, when given, is what the tool does without a subcommand (gantryd's service); its options
// are the tool's own.
inline int run_tool(const char* tool, const char* description, const std::vector<Subcommand>& subs, int argc,
                    char** argv, std::function<std::function<int()>(CLI::App&)> root = {}, const ToolHooks& hooks = {}) {
  CLI::App app{description};
  if (root) app.require_subcommand(0, 1);
  else app.require_subcommand(1);
  app.fallthrough();
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log progress to standard error");
  if (hooks.options) hooks.options(app);
  std::function<int()> root_action = root ? root(app) : std::function<int()>();
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
  for (const auto& s : subs) {
    CLI::App* sub = app.add_subcommand(s.name, s.help);
    commands.emplace_back(sub, s.add(*sub));
  }
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  // Logs go to standard error: standard output is the command's result (and a service's readiness line).
  // Each line: local date and time with its UTC offset, the level (coloured on a terminal: warnings
  // yellow, errors red) and the program: "2026-12-24 15:04:16.223 +00:00 warning gantryd: ...".
  std::shared_ptr<spdlog::logger> own = hooks.logger ? hooks.logger(tool) : nullptr;
  spdlog::set_default_logger(own ? own : spdlog::stderr_color_mt(tool));
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);
  if (!own) spdlog::set_pattern(kLogPattern);
  auto run = [&](const std::string& name, const std::function<int()>& action) {
    const std::string who = name.empty() ? std::string(tool) : std::string(tool) + " " + name;
    try {
      try {
        return action();
      } catch (const std::exception& e) {
        if (hooks.exit_code)
          if (const auto code = hooks.exit_code(e, who)) return *code;
        throw;
      }
    } catch (const brdf::InputError& e) {
      std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
      return 2;
    } catch (const std::filesystem::filesystem_error& e) {
      // A path the file system refuses (a loop of symbolic links, a name too long, a read-only
      // folder): the path and the system's reason, not the library's wording.
      std::string paths = e.path1().string();
      if (!e.path2().empty()) paths += " -> " + e.path2().string();
      std::fprintf(stderr, "%s: error: %s: %s\n", who.c_str(), paths.empty() ? "a path" : paths.c_str(),
                   e.code().message().c_str());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: failure: %s\n", who.c_str(), e.what());
      return 1;
    }
  };
  for (auto& [sub, action] : commands)
    if (sub->parsed()) return run(sub->get_name(), action);
  if (root_action) {
    if (!verbose) spdlog::set_level(spdlog::level::info);  // a service logs what it does
    return run("", root_action);
  }
  return 2;
}

}  // namespace cli
