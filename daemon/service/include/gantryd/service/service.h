#pragma once
// gantryd as a service: owns one gantry (a ScanSession) for as long as it runs and executes scan jobs
// from a queue, one at a time, on a worker thread. Every public call is thread-safe and returns at
// once (the HTTP handlers call them); the emergency stop stops every axis from the calling thread.
//
// Data folder (docs/operations.md):
//   DATA/scans/ID/        one folder per scan (scan_job.h)
//   DATA/history.sqlite   the history (history.h)
//   DATA/lock             held while a service uses the folder (a second one is refused)
//   LOCK_DIR/gantryd-NAME.lock  held while a service owns the gantry NAME (its config's /name)
//
// States: idle | running | paused (the running scan holds after its current sample) | estop (latched
// until reset; the queue does not start scans) | stopping.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "gantryd/engine/job_control.h"
#include "gantryd/engine/owner_lock.h"
#include "gantryd/engine/scan_job.h"
#include "gantryd/service/event_bus.h"
#include "gantryd/service/history.h"

namespace gantry::daemon {

// A refused call, with the HTTP status it maps to (400 bad field, 404 unknown, 409 wrong state).
class ServiceError : public std::runtime_error {
 public:
  ServiceError(int http_status, const std::string& message, std::string field = {})
      : std::runtime_error(message), status_(http_status), field_(std::move(field)) {}
  int http_status() const { return status_; }
  const std::string& field() const { return field_; }

 private:
  int status_;
  std::string field_;
};

struct ServiceOptions {
  std::filesystem::path config, model, data;
  std::optional<std::filesystem::path> materials;  // folder of materials a simulated scan may name
  bool home_on_start = false;
  std::size_t max_queue = 64;
  // Where the gantry's own lock lives (one daemon per gantry, whatever its data folder); none: not
  // taken (a service inside another command that owns its simulated gantry).
  std::optional<std::filesystem::path> lock_dir;
  // The plan cache's folder (docs/cli.md, "The plan cache"); none: DATA/cache/plans.
  std::optional<std::filesystem::path> plan_cache;
};

class Service {
 public:
  // Loads the gantry and the model, connects the devices, opens the data folder and its history,
  // marks scans that were running or queued when the last service ended as interrupted, starts the
  // worker. InputError/ConfigError for a bad config, model or folder.
  explicit Service(ServiceOptions o);
  ~Service();  // shutdown(): the running scan is interrupted (journal kept), the axes stopped
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  nlohmann::json status();
  // Validates the request (ServiceError 400 naming the field) and queues it: {"scan", "state", "position"}.
  nlohmann::json submit(const nlohmann::json& body);
  nlohmann::json scan(const std::string& id);            // 404 for an unknown id
  nlohmann::json cancel(const std::string& id);          // a queued scan; 409 once it runs
  nlohmann::json resume_scan(const std::string& id);     // an interrupted, aborted, stopped or failed scan, queued again
  nlohmann::json pause();                                // 409 when no scan runs
  nlohmann::json resume();                               // a paused scan
  nlohmann::json abort();                                // the running scan
  nlohmann::json estop();                                // from any state; latched
  nlohmann::json reset();                                // clears a latched e-stop
  nlohmann::json home();                                 // homes the axes now (409 while a scan runs)
  nlohmann::json history(const HistoryQuery& q);
  // Reference names for QC jobs: {"name", "scan"} names a complete scan (400 naming the field, 409
  // when the scan is not complete or the name is taken); the list by name; removing one (404 unknown).
  nlohmann::json name_reference(const nlohmann::json& body);
  nlohmann::json references();
  nlohmann::json remove_reference(const std::string& name);
  // Scan time against expected error for n = 1..40 on this gantry and model (scan_budget.h): computed
  // once in the background (202 {"state": "computing"} meanwhile), kept in DATA/cache.
  nlohmann::json budget();
  std::filesystem::path budget_png();  // ServiceError 202 while computing, 404 when no plot could be made
  // The files of a scan's folder ("frames/NAME" for raw frames), and one of them by that name only.
  std::vector<std::string> files(const std::string& id);
  std::filesystem::path file(const std::string& id, const std::string& name);
  EventBus& events() { return events_; }
  // Ends the service: the queue stops, a running scan ends as interrupted (resumable), the axes stop.
  void shutdown();
  // Whether the worker is alive and not stuck (the systemd watchdog): it checks in at least every
  // few seconds while idle, and after every sample while scanning.
  bool healthy(double max_silence_s) const;

  static bool valid_id(const std::string& id);

 private:
  struct Job {
    std::string id;
    ScanRequest request;
    ScanState state = ScanState::queued;
    bool resume = false;
    std::shared_ptr<JobControl> control;
    ScanProgress progress;
    HistoryRecord record;
    std::optional<std::string> error;
  };
  void open_gantry();  // history, session, devices; interrupted scans marked
  void worker();
  void run(const std::string& id);
  std::string new_id();
  std::filesystem::path folder(const std::string& id) const;
  Job& job_locked(const std::string& id);
  HistoryRecord record_of(const std::string& id);
  std::shared_ptr<const brdf::Material> material(const std::string& spec) const;
  void check_material(const std::string& spec) const;
  std::vector<std::string> material_names() const;  // the --materials folder's .binary and .json files, without extension
  // A QC reference: a complete scan of this service by id, else a material as `material`.
  QcReference reference(const std::string& spec) const;
  // What the service takes beyond the request's own format (named direction sets and their n, no
  // sim_seed); ServiceError 400 naming the field. For new scans and for a resumed scan's request.json.
  void check_request(const ScanRequest& r) const;
  std::string state_locked() const;
  // A history write whose failure (a full disk) cannot end the caller: logged and shown by status();
  // under m_.
  void put_history(const HistoryRecord& r) noexcept;
  void publish_state_locked();
  nlohmann::json gantry_state();

  ServiceOptions o_;
  std::unique_ptr<OwnerLock> data_lock_, gantry_lock_;
  std::unique_ptr<ScanSession> session_;
  std::unique_ptr<History> history_;
  EventBus events_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::map<std::string, Job> jobs_;
  std::deque<std::string> queue_;
  std::optional<std::string> current_;
  bool estop_ = false, stopping_ = false, homing_ = false;
  std::string history_error_;  // the last history write that failed, until one succeeds
  std::map<std::string, HistoryRecord> unsaved_;  // records whose last write failed: what scan() and history() show
  std::atomic<bool> estop_requested_{false};  // for a homing run outside a scan
  int id_counter_ = 0;
  std::atomic<double> last_beat_s_{0};
  std::thread worker_;
  std::thread budget_thread_;
  bool budget_running_ = false;
  int budget_rows_done_ = 0;       // of the computation running (under m_)
  double budget_started_s_ = 0;    // wall time it began
  std::string budget_error_;
  std::atomic<bool> budget_cancel_{false};
  std::filesystem::path budget_file(const char* ext) const;
  // The cached budget's expectation for n samples (nullopt when there is none yet).
  std::optional<ExpectedError> expected_error(int n) const;
};

}  // namespace gantry::daemon
