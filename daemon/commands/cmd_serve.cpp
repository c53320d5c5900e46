// `gantryd --config FILE [--listen HOST:PORT] [--data DIR]`: the service (docs/operations.md).
#include <signal.h>
#include <systemd/sd-daemon.h>

#include <cstdio>
#include <memory>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "commands.h"
#include "gantryd/engine/dry_run.h"
#include "gantryd/service/http_api.h"
#include "gantryd/service/service.h"

namespace gantry::daemon::cli {

Action add_serve(CLI::App& app) {
  struct Args {
    std::string config, model, data = "gantry-data", listen = "127.0.0.1:8750", token_file, materials, lock_dir = "/run/lock",
                plan_cache;
    bool home = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--config", a->config, "Gantry description (JSON): runs the service on it");
  app.add_option("--listen", a->listen, "HOST:PORT of the HTTP API (outside loopback only with --token-file)")->capture_default_str();
  app.add_option("--data", a->data, "Data folder: scans, history, lock")->capture_default_str();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--token-file", a->token_file, "File with the API's bearer token (mode 600)");
  app.add_option("--materials", a->materials, "Folder of materials a simulated scan may name (MERL .binary, NBRDF .json)");
  app.add_option("--lock-dir", a->lock_dir, "Folder of the gantry's lock (gantryd-NAME.lock): one daemon per gantry")->capture_default_str();
  app.add_flag("--home", a->home, "Home the axes at start");
  app.add_option("--plan-cache", a->plan_cache, "Folder of the plan cache (default: DATA/cache/plans)");
  return [a]() -> int {
    if (a->config.empty()) throw brdf::InputError("--config FILE is required (or a subcommand; --help lists them)");
    // SIGTERM and SIGINT are taken by this thread only (sigtimedwait); blocked before any thread starts.
    sigset_t sigs;
    sigemptyset(&sigs);
    sigaddset(&sigs, SIGTERM);
    sigaddset(&sigs, SIGINT);
    pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
    signal(SIGPIPE, SIG_IGN);

    ServiceOptions so;
    so.config = a->config;
    so.model = a->model.empty() ? default_model_path() : std::filesystem::path(a->model);
    so.data = a->data;
    if (!a->materials.empty()) so.materials = a->materials;
    so.home_on_start = a->home;
    so.lock_dir = a->lock_dir;
    if (!a->plan_cache.empty()) so.plan_cache = a->plan_cache;
    std::filesystem::create_directories(*so.lock_dir);
    ApiOptions ao;
    std::tie(ao.host, ao.port) = parse_listen(a->listen);
    if (!a->token_file.empty()) ao.token_file = a->token_file;
    if (!is_loopback_host(ao.host) && !ao.token_file)
      throw brdf::InputError("--listen " + a->listen + ": an address outside loopback needs --token-file");
    if (ao.token_file) read_token_file(*ao.token_file);  // refused before the gantry is touched

    // The port first: a second daemon is refused before it touches the gantry.
    ApiServer api(ao);
    Service service(so);
    api.attach(service);
    spdlog::info("gantryd: serving {} on http://{}:{} (data {})", a->config, ao.host, api.port(), a->data);
    std::printf("gantryd: listening on %s:%d\n", ao.host.c_str(), api.port());
    std::fflush(stdout);
    sd_notifyf(0, "READY=1\nSTATUS=serving on %s:%d", ao.host.c_str(), api.port());

    std::uint64_t watchdog_us = 0;
    const bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0;
    const double beat_s = watchdog ? static_cast<double>(watchdog_us) * 1e-6 / 2 : 1.0;
    timespec wait{static_cast<time_t>(beat_s), static_cast<long>((beat_s - static_cast<time_t>(beat_s)) * 1e9)};
    if (wait.tv_sec == 0 && wait.tv_nsec < 100'000'000) wait.tv_nsec = 100'000'000;
    int sig = 0;
    while (true) {
      sig = sigtimedwait(&sigs, nullptr, &wait);
      if (sig > 0) break;
      // Only a worker that checked in recently keeps the watchdog quiet: a hung scan gets restarted.
      if (watchdog && service.healthy(static_cast<double>(watchdog_us) * 1e-6)) sd_notify(0, "WATCHDOG=1");
    }
    spdlog::info("gantryd: {}: stopping the axes, journaling, exiting", sig == SIGTERM ? "SIGTERM" : "SIGINT");
    sd_notify(0, "STOPPING=1");
    api.stop();
    service.shutdown();
    spdlog::info("gantryd: stopped");
    return 0;
  };
}

}  // namespace gantry::daemon::cli
