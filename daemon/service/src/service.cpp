#include "gantryd/service/service.h"

#include "base/request_fields.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <regex>
#include <set>

#include <spdlog/spdlog.h>

#include "base/closest_names.h"
#include "base/error.h"
#include "base/input_file.h"
#include "brdf/dirs_file.h"
#include "brdf/named_sets.h"
#include "gantry/config.h"
#include "gantryd/engine/device_check.h"
#include "gantryd/engine/scan_budget.h"
#include "gantryd/engine/truth_material.h"
#include "gantryd/formats/journal.h"
#include "sim/world.h"

namespace gantry::daemon {
namespace {

namespace fs = std::filesystem;

// Why queued scans wait while the e-stop is latched, and what lets them go (status, scan records).
constexpr const char* kHeldByEstop = "the emergency stop is latched: no queued scan starts until `gantryctl reset` (POST /api/v1/reset)";

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}


// Samples a scan's journal holds, read as the resume reads it (parse_journal): the distinct indices
// (a sample measured once more is one sample; a torn last line is none). A journal the resume would
// refuse counts none, with the reason logged; the resume then reports it.
int journaled(const fs::path& journal, const GantryConfig& g, int plan_size) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(journal, ec))) return 0;
  try {
    const std::string text = brdf::read_file_unnoted(journal, kMaxJournalBytes, "journal");
    std::set<int> indices;
    for (const auto& s : parse_journal(text, g, plan_size, journal.string()).samples) indices.insert(s.index);
    return static_cast<int>(indices.size());
  } catch (const brdf::InputError& e) {
    spdlog::warn("{}", e.what());
    return 0;
  }
}

// A scan's history figures from its report.json: at the end of the scan, and at a start after a kill
// that came between the report and the history, so that the two never disagree.
void record_report(HistoryRecord& r, const nlohmann::json& rep) {
  if (!rep.is_object()) return;
  auto number = [&](const nlohmann::json::json_pointer& p) -> std::optional<double> {
    if (rep.contains(p) && rep[p].is_number()) return rep[p].get<double>();
    return std::nullopt;
  };
  if (const auto st = state_from_name(rep.value("status", std::string())); st && is_final(*st)) r.status = *st;
  r.error = rep.value("error", std::string());
  if (rep.contains("samples") && rep["samples"].is_array()) r.samples_done = static_cast<int>(rep["samples"].size());
  r.mapped_rmse = number("/truth/mapped_rmse"_json_pointer);
  r.mapped_rmse_noise_free = number("/truth/mapped_rmse_noise_free"_json_pointer);
  r.scan_time_s = number("/times/total_s"_json_pointer);
  if (rep.contains("qc") && rep["qc"].is_object()) {
    const nlohmann::json& q = rep["qc"];
    if (r.status == ScanState::complete) r.qc_verdict = q.value("verdict", std::string());
    nlohmann::json c = nlohmann::json::object();
    for (const auto& x : q.value("criteria", nlohmann::json::array())) c[x.value("name", std::string("?"))] = x.value("value", nlohmann::json());
    r.qc_figures = nlohmann::json{{"reference", q.value("/reference/spec"_json_pointer, nlohmann::json())},
                                  {"samples_used", q.value("samples_used", nlohmann::json())}, {"criteria", c}}.dump();
  }
}

bool safe_name(const std::string& s) {
  static const std::regex re(R"([A-Za-z0-9_][A-Za-z0-9._-]{0,127})");
  return s.size() <= 128 && std::regex_match(s, re);
}

}  // namespace

bool Service::valid_id(const std::string& id) {
  static const std::regex re(R"([A-Za-z0-9][A-Za-z0-9-]{0,63})");
  return id.size() <= 64 && std::regex_match(id, re);
}

Service::Service(ServiceOptions o) : o_(std::move(o)) {
  if (o_.data.empty()) throw brdf::InputError("data: no data folder given");
  if (fs::exists(o_.data) && !fs::is_directory(o_.data)) throw brdf::InputError("data " + o_.data.string() + ": not a folder");
  fs::create_directories(o_.data / "scans");
  const std::string holder = "pid " + std::to_string(::getpid()) + ", data " + fs::absolute(o_.data).string() + ", config " +
                             o_.config.string() + ", since " + utc_now_iso();
  data_lock_ = std::make_unique<OwnerLock>(o_.data / "lock", "data " + o_.data.string(), holder);
  if (o_.lock_dir) {
    const std::string name = load_gantry_config(o_.config.string()).name;
    gantry_lock_ = std::make_unique<OwnerLock>(*o_.lock_dir / lock_file_name("gantryd-", name), "gantry \"" + name + "\"", holder);
  }
  open_gantry();
  last_beat_s_ = wall_s();
  worker_ = std::thread([this] { worker(); });
}

void Service::open_gantry() {
  if (o_.materials && !fs::is_directory(*o_.materials))
    throw brdf::InputError("materials " + o_.materials->string() + ": not a folder");
  history_ = std::make_unique<History>(o_.data / "history.sqlite");
  // The plan cache before the model: a model file checked by an earlier run (or service) and unchanged
  // since is not hashed again (PlanCache::verified_models).
  session_ = std::make_unique<ScanSession>(o_.config, o_.model, BackendOptions{}, std::nullopt,
                                           PlanCache(o_.plan_cache ? *o_.plan_cache : o_.data / "cache" / "plans"));
  session_->set_material_resolver([this](const std::string& spec) { return material(spec); });
  session_->set_reference_resolver([this](const std::string& spec) { return reference(spec); });
  // Scans the last service left running or queued.
  for (auto r : history_->with_status({ScanState::running, ScanState::queued})) {
    r.status = ScanState::interrupted;
    if (valid_id(r.id)) {
      remove_leftovers(folder(r.id));
      r.samples_done = journaled(folder(r.id) / "journal.jsonl", session_->gantry().config, r.n);
    }
    r.error = "the service ended while the scan was " + std::string(r.started_at.empty() ? "queued" : "running");
    if (r.ended_at.empty()) r.ended_at = utc_now_iso();
    // Ended after its report and before its history: the report is what happened.
    const fs::path rep = folder(r.id) / "report.json";
    if (valid_id(r.id) && fs::is_regular_file(fs::symlink_status(rep))) {
      try {
        const nlohmann::json j = brdf::read_json_for_display(rep, "report of scan " + r.id);
        if (state_from_name(j.value("status", std::string())) == ScanState::complete) record_report(r, j);
      } catch (const brdf::InputError& e) {
        spdlog::warn("{}", e.what());
      }
    }
    put_history(r);
    spdlog::warn("scan {} ({}) was interrupted: {} of {} samples journaled; `gantryctl resume {}` continues it", r.id, r.name,
                 r.samples_done, r.n, r.id);
  }
  if (auto s = session_->scanner().connect(); !s) spdlog::warn("connecting the devices: {}", s.fault().describe());
  if (o_.home_on_start) {
    if (auto s = session_->scanner().park([this] { return estop_requested_.load(); }); !s)
      spdlog::warn("homing at start: {}", s.fault().describe());
  }
}

Service::~Service() { shutdown(); }

void Service::shutdown() {
  {
    std::lock_guard lock(m_);
    if (stopping_ && !worker_.joinable()) return;
    stopping_ = true;
    if (current_) jobs_.at(*current_).control->stop(StopKind::shutdown);
    for (const auto& id : queue_) {
      auto& j = jobs_.at(id);
      j.state = j.record.status = ScanState::interrupted;
      j.record.error = "the service ended while the scan was queued";
      j.record.ended_at = utc_now_iso();
      put_history(j.record);
    }
    queue_.clear();
  }
  cv_.notify_all();
  budget_cancel_ = true;
  if (worker_.joinable()) worker_.join();
  if (budget_thread_.joinable()) budget_thread_.join();
  if (session_) session_->stop_all_axes().ok();
  events_.close();
}

void Service::put_history(const HistoryRecord& r) noexcept {
  try {
    history_->put(r);
    history_error_.clear();
    unsaved_.erase(r.id);
  } catch (const std::exception& e) {
    unsaved_[r.id] = r;
    history_error_ = std::string("scan ") + r.id + " (" + state_name(r.status) + "): " + e.what();
    spdlog::error("history: {}; the service goes on, the scan's folder and journal keep what was measured", history_error_);
  }
}

bool Service::healthy(double max_silence_s) const { return wall_s() - last_beat_s_.load() <= max_silence_s; }

std::string Service::new_id() {
  // Sortable and unique in this folder: the UTC second and a counter.
  const std::string t = utc_now_iso();  // 2026-12-15T20:10:00Z
  std::string stamp;
  for (char c : t)
    if (std::isdigit(static_cast<unsigned char>(c))) stamp += c;
  while (true) {
    char id[48];
    std::snprintf(id, sizeof id, "%s-%s-%03d", stamp.substr(0, 8).c_str(), stamp.substr(8, 6).c_str(), ++id_counter_ % 1000);
    if (!jobs_.count(id) && !fs::exists(folder(id))) return id;
  }
}

fs::path Service::folder(const std::string& id) const { return o_.data / "scans" / id; }

std::shared_ptr<const brdf::Material> Service::material(const std::string& spec) const {
  if (built_in_material(spec)) return open_truth_material(spec);
  check_material(spec);
  for (const char* ext : {"", ".binary", ".json"}) {
    const fs::path p = *o_.materials / (spec + ext);
    if (fs::is_regular_file(fs::symlink_status(p))) return open_truth_material(p.string());
  }
  throw RequestError("material", "unknown material \"" + spec + "\"");
}

void Service::check_material(const std::string& spec) const {
  if (spec.empty() || built_in_material(spec)) return;
  if (!o_.materials) throw RequestError("material", "\"" + spec + "\": this service takes analytic:INDEX[:SEED] and sample:NAME only (no --materials folder)");
  if (!safe_name(spec)) throw RequestError("material", "\"" + spec + "\" is not a material name (letters, digits, . _ -; no folders)");
  for (const char* ext : {"", ".binary", ".json"})
    if (fs::is_regular_file(fs::symlink_status(*o_.materials / (spec + ext)))) return;
  throw RequestError("material", "unknown material \"" + spec + "\" (not in " + o_.materials->string() + ")" +
                                     brdf::did_you_mean(spec, material_names()));
}

std::vector<std::string> Service::material_names() const {
  std::vector<std::string> names;
  for (const auto& p : material_files(*o_.materials)) names.push_back(p.stem().string());
  return names;
}

QcReference Service::reference(const std::string& spec) const {
  if (valid_id(spec))
    if (const auto r = history_->get(spec)) {
      if (r->status != ScanState::complete)
        throw RequestError("qc/reference", "scan " + spec + " is " + state_name(r->status) + ", not complete: it cannot be a reference");
      return scan_reference(folder(spec), spec, [this](const std::string& m) { return material(m); });
    }
  // A name given to a complete scan (POST /references).
  if (safe_name(spec))
    if (const auto named = history_->reference(spec)) {
      QcReference r = scan_reference(folder(named->scan), spec, [this](const std::string& m) { return material(m); });
      r.name = spec + " (scan " + named->scan + ")";
      return r;
    }
  try {
    check_material(spec);
  } catch (const RequestError& e) {
    throw RequestError("qc/reference", std::string(e.what()).substr(10) + " (nor a scan id or reference name of this service)");
  }
  return material_reference(spec, material(spec));
}

nlohmann::json Service::name_reference(const nlohmann::json& body) {
  if (!body.is_object()) throw RequestError("(body)", "not a JSON object");
  brdf::only_fields(body, "", {"name", "scan"});
  if (!body.contains("name")) throw RequestError("name", "missing");
  if (!body.contains("scan")) throw RequestError("scan", "missing");
  const std::string name = brdf::field_text(body["name"], "name"), scan = brdf::field_text(body["scan"], "scan");
  if (!safe_name(name) || name.size() > 64)
    throw RequestError("name", "\"" + name.substr(0, 64) + "\" is not a reference name (1 to 64 letters, digits, . _ -)");
  // A name of a scan id's form could later be the id of a scan: --reference would then be ambiguous.
  static const std::regex scan_id_form(R"([0-9]{8}-[0-9]{6}-[0-9]+)");
  if (std::regex_match(name, scan_id_form) || (valid_id(name) && history_->get(name)))
    throw RequestError("name", "\"" + name + "\" has the form of a scan id (YYYYMMDD-HHMMSS-NNN); choose another name");
  if (o_.materials)
    for (const auto& m : material_names())
      if (m == name) throw RequestError("name", "\"" + name + "\" is a material of " + o_.materials->string() + "; choose another name");
  const HistoryRecord r = record_of(scan);
  if (r.status != ScanState::complete)
    throw ServiceError(409, "scan " + scan + " is " + state_name(r.status) + ", not complete: it cannot be a reference");
  const ReferenceName ref{name, scan, utc_now_iso()};
  if (!history_->name_reference(ref)) {
    const auto held = history_->reference(name);
    throw ServiceError(409, "\"" + name + "\" already names scan " + (held ? held->scan : std::string("?")) +
                                "; remove it first (gantryctl reference remove " + name + ")");
  }
  spdlog::info("reference {} names scan {}", name, scan);
  return {{"name", name}, {"scan", scan}, {"named_at", ref.named_at}};
}

nlohmann::json Service::references() {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : history_->references()) {
    nlohmann::json j = {{"name", r.name}, {"scan", r.scan}, {"named_at", r.named_at}};
    if (const auto rec = history_->get(r.scan)) {
      j["scan_name"] = rec->name;
      j["material"] = rec->material;
      j["n"] = rec->n;
      j["ended_at"] = rec->ended_at;
    }
    a.push_back(j);
  }
  return {{"references", a}};
}

nlohmann::json Service::remove_reference(const std::string& name) {
  if (!history_->remove_reference(name)) throw ServiceError(404, "no reference named \"" + name.substr(0, 64) + "\"");
  return {{"removed", name}};
}

Service::Job& Service::job_locked(const std::string& id) {
  auto it = jobs_.find(id);
  if (it == jobs_.end()) throw ServiceError(404, "no scan " + id + " is queued or running");
  return it->second;
}

HistoryRecord Service::record_of(const std::string& id) {
  if (!valid_id(id)) throw ServiceError(404, "unknown scan id \"" + id.substr(0, 64) + "\"");
  {
    std::lock_guard lock(m_);
    if (auto it = unsaved_.find(id); it != unsaved_.end()) return it->second;
  }
  auto r = history_->get(id);
  if (!r) throw ServiceError(404, "unknown scan id \"" + id + "\"");
  return *r;
}

std::string Service::state_locked() const {
  if (stopping_) return "stopping";
  if (estop_) return "estop";
  if (current_) return jobs_.at(*current_).control->paused() ? "paused" : "running";
  return "idle";
}

void Service::publish_state_locked() {
  nlohmann::json d = {{"state", state_locked()}, {"scan", current_ ? nlohmann::json(*current_) : nlohmann::json(nullptr)},
                      {"queued", queue_.size()}};
  events_.publish("state", d);
}

nlohmann::json Service::gantry_state() {
  const auto& cfg = session_->gantry().config;
  nlohmann::json axes = nlohmann::json::array();
  for (auto& a : session_->devices().axes) {
    auto st = a->state();
    if (!st) {
      axes.push_back({{"name", a->spec().name}, {"fault", st.fault().describe()}});
      continue;
    }
    axes.push_back({{"name", a->spec().name}, {"unit", a->spec().unit()}, {"position", st->position},
                    {"target", st->target}, {"homed", st->homed}, {"moving", st->moving}, {"alarm", st->alarm},
                    {"alarm_text", st->alarm_text}});
  }
  nlohmann::json light;
  if (auto st = session_->devices().light->state()) light = {{"on", st->on}, {"on_time_s", st->on_time_s}, {"lamp_ok", st->lamp_ok}};
  else light = {{"fault", st.fault().describe()}};
  nlohmann::json camera;
  if (auto cs = session_->devices().camera->stats()) camera = camera_stats_json(*cs);
  else camera = {{"fault", cs.fault().describe()}};
  return {{"name", cfg.name}, {"config_hash", cfg.hash}, {"simulated", session_->simulated()}, {"axes", axes}, {"light", light},
          {"camera", camera}, {"model_checksum", session_->model().checksum_hex()}};
}

nlohmann::json Service::status() {
  nlohmann::json s;
  {
    std::lock_guard lock(m_);
    s["state"] = state_locked();
    s["estop"] = estop_;
    if (!history_error_.empty()) s["history_error"] = history_error_;
    nlohmann::json q = nlohmann::json::array();
    for (const auto& id : queue_) q.push_back(id);
    s["queue"] = q;
    if (estop_ && !queue_.empty()) s["held"] = kHeldByEstop;
    s["event_seq"] = events_.last_seq();
    if (current_) {
      const Job& j = jobs_.at(*current_);
      s["scan"] = j.id;
      s["name"] = j.request.name;
      s["stage"] = j.progress.stage;
      s["samples_done"] = j.progress.done;
      s["samples_total"] = j.progress.total ? j.progress.total : j.request.samples;
      s["progress"] = to_json(j.progress);
    } else {
      s["scan"] = nullptr;
      s["samples_done"] = 0;
      s["samples_total"] = 0;
    }
  }
  s["gantry"] = gantry_state();
  return s;
}

void Service::check_request(const ScanRequest& r) const {
  if (r.sim_seed) throw ServiceError(400, "sim_seed: the service's simulation keeps the seed of its config (/simulation/seed)", "sim_seed");
  const brdf::NamedSetInfo* set = brdf::named_set(r.directions);
  if (!set || !set->point)
    throw ServiceError(400, "directions: \"" + r.directions.substr(0, 64) + "\" is not " + brdf::point_set_names(), "directions");
  if (!brdf::set_has(*set, r.samples))
    throw ServiceError(400, "samples: " + std::to_string(r.samples) + " directions of " + r.directions + " do not exist (" +
                                brdf::counts_text(*set) + ")",
                       "samples");
}

nlohmann::json Service::submit(const nlohmann::json& body) {
  ScanRequest r;
  try {
    r = scan_request_from_json(body);
  } catch (const RequestError& e) {
    throw ServiceError(400, e.what(), e.field());
  }
  check_request(r);
  try {
    session_->check_material_allowed(r);
  } catch (const RequestError& e) {
    throw ServiceError(400, e.what(), e.field());
  }
  try {
    check_material(r.material);
    if (built_in_material(r.material)) open_truth_material(r.material);
  } catch (const brdf::InputError& e) {
    throw ServiceError(400, e.what(), "material");
  }
  if (r.qc) {
    try {
      reference(r.qc->reference);
    } catch (const RequestError& e) {
      throw ServiceError(400, e.what(), e.field());
    } catch (const brdf::InputError& e) {
      throw ServiceError(400, std::string("qc/reference: ") + e.what(), "qc/reference");
    }
  }
  std::lock_guard lock(m_);
  if (stopping_) throw ServiceError(503, "the service is stopping");
  if (queue_.size() >= o_.max_queue) throw ServiceError(429, "the queue is full (" + std::to_string(o_.max_queue) + " scans)");
  const std::uint64_t seq = events_.last_seq();
  const std::string id = new_id();
  Job j;
  j.id = id;
  j.request = r;
  j.state = ScanState::queued;
  j.control = std::make_shared<JobControl>();
  j.record.id = id;
  j.record.name = r.name;
  j.record.operator_name = r.operator_name;
  j.record.material = r.material;
  j.record.n = r.samples;
  j.record.queued_at = utc_now_iso();
  j.record.status = ScanState::queued;
  j.record.model_checksum = session_->model().checksum_hex();
  j.record.config_hash = session_->gantry().config.hash;
  try {
    fs::create_directory(folder(id));
    brdf::write_json(folder(id) / "request.json", to_json(r));  // a scan interrupted while queued resumes from it
    history_->put(j.record);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(folder(id), ec);
    throw ServiceError(507, std::string("the scan cannot be recorded, nothing was queued: ") + e.what());
  }
  jobs_.emplace(id, std::move(j));
  queue_.push_back(id);
  const std::size_t pos = queue_.size();
  publish_state_locked();
  cv_.notify_all();
  return {{"scan", id}, {"state", state_name(ScanState::queued)}, {"position", pos}, {"event_seq", seq}};
}

nlohmann::json Service::scan(const std::string& id) {
  if (!valid_id(id)) throw ServiceError(404, "unknown scan id \"" + id.substr(0, 64) + "\"");
  {
    std::lock_guard lock(m_);
    if (auto it = jobs_.find(id); it != jobs_.end()) {
      nlohmann::json j = to_json(it->second.record);
      j["state"] = state_name(it->second.state);
      j["progress"] = to_json(it->second.progress);
      // The scan's end is published under this lock: events after event_seq include it.
      j["event_seq"] = events_.last_seq();
      if (const auto q = std::find(queue_.begin(), queue_.end(), id); q != queue_.end()) {
        j["position"] = q - queue_.begin() + 1;
        if (estop_) j["held"] = kHeldByEstop;
      }
      return j;
    }
  }
  const HistoryRecord r = record_of(id);
  nlohmann::json j = to_json(r);
  j["state"] = state_name(r.status);
  const fs::path rep = folder(id) / "report.json";
  if (fs::is_regular_file(fs::symlink_status(rep))) {
    try {
      j["report"] = brdf::read_json_for_display(rep, "report of scan " + id);
    } catch (const brdf::InputError& e) {
      j["report_error"] = e.what();
    }
  }
  return j;
}

nlohmann::json Service::cancel(const std::string& id) {
  std::lock_guard lock(m_);
  if (!valid_id(id)) throw ServiceError(404, "unknown scan id");
  auto it = std::find(queue_.begin(), queue_.end(), id);
  if (it == queue_.end()) {
    if (current_ == id) throw ServiceError(409, "scan " + id + " is running: abort it instead");
    throw ServiceError(jobs_.count(id) || history_->get(id) ? 409 : 404, "scan " + id + " is not queued");
  }
  queue_.erase(it);
  Job& j = jobs_.at(id);
  j.state = j.record.status = ScanState::cancelled;
  j.record.ended_at = utc_now_iso();
  put_history(j.record);
  jobs_.erase(id);
  events_.publish("scan", {{"scan", id}, {"status", state_name(ScanState::cancelled)}});
  publish_state_locked();
  return {{"scan", id}, {"state", state_name(ScanState::cancelled)}};
}

nlohmann::json Service::resume_scan(const std::string& id) {
  HistoryRecord r = record_of(id);
  std::lock_guard lock(m_);
  if (jobs_.count(id)) throw ServiceError(409, "scan " + id + " is already queued or running");
  if (!is_resumable(r.status))
    throw ServiceError(409, "scan " + id + " is " + state_name(r.status) + ": only interrupted, aborted, stopped or failed scans resume");
  ScanRequest req;
  try {
    req = scan_request_from_json(brdf::read_json_for_display(folder(id) / "request.json", "request of scan " + id));
    check_request(req);  // as strictly as a new one: no directions file, no sim_seed
  } catch (const RequestError& e) {
    throw ServiceError(409, std::string("scan ") + id + " cannot resume: request.json: " + e.what());
  } catch (const ServiceError& e) {
    throw ServiceError(409, std::string("scan ") + id + " cannot resume: request.json: " + e.what());
  } catch (const brdf::InputError& e) {
    throw ServiceError(409, std::string("scan ") + id + " cannot resume: " + e.what());
  }
  if (queue_.size() >= o_.max_queue) throw ServiceError(429, "the queue is full");
  const std::uint64_t seq = events_.last_seq();
  Job j;
  j.id = id;
  j.request = req;
  j.state = ScanState::queued;
  j.resume = fs::exists(folder(id) / "plan.json") || fs::exists(folder(id) / "journal.jsonl");
  j.control = std::make_shared<JobControl>();
  r.samples_done = journaled(folder(id) / "journal.jsonl", session_->gantry().config, r.n);
  j.record = r;
  j.record.status = ScanState::queued;
  j.record.error.clear();
  j.record.ended_at.clear();
  try {
    history_->put(j.record);
  } catch (const std::exception& e) {
    throw ServiceError(507, std::string("the resume cannot be recorded, nothing was queued: ") + e.what());
  }
  jobs_.emplace(id, std::move(j));
  queue_.push_back(id);
  publish_state_locked();
  cv_.notify_all();
  return {{"scan", id}, {"state", state_name(ScanState::queued)}, {"position", queue_.size()}, {"resumed_samples", r.samples_done}, {"event_seq", seq}};
}

nlohmann::json Service::pause() {
  std::lock_guard lock(m_);
  if (!current_) throw ServiceError(409, "no scan is running");
  jobs_.at(*current_).control->pause();
  publish_state_locked();
  return {{"scan", *current_}, {"state", state_name(ScanState::paused)}, {"note", "the scan holds after its current sample"}};
}

nlohmann::json Service::resume() {
  std::lock_guard lock(m_);
  if (!current_) throw ServiceError(409, "no scan is running");
  Job& j = jobs_.at(*current_);
  if (!j.control->paused()) throw ServiceError(409, "scan " + j.id + " is not paused");
  j.control->resume();
  publish_state_locked();
  return {{"scan", j.id}, {"state", state_name(ScanState::running)}};
}

nlohmann::json Service::abort() {
  std::lock_guard lock(m_);
  if (!current_) throw ServiceError(409, "no scan is running");
  jobs_.at(*current_).control->stop(StopKind::abort);
  jobs_.at(*current_).control->resume();
  return {{"scan", *current_}, {"state", "aborting"}};
}

nlohmann::json Service::estop() {
  // The axes first, from this thread, whatever the worker is doing.
  estop_requested_ = true;
  const hw::Status stopped = session_->stop_all_axes();
  std::lock_guard lock(m_);
  estop_ = true;
  nlohmann::json r = {{"state", "estop"}};
  if (current_) {
    jobs_.at(*current_).control->stop(StopKind::estop);
    r["scan"] = *current_;
  }
  if (!stopped) r["fault"] = stopped.fault().describe();
  spdlog::warn("EMERGENCY STOP{}", stopped ? "" : ": " + stopped.fault().describe());
  publish_state_locked();
  cv_.notify_all();
  return r;
}

nlohmann::json Service::reset() {
  std::lock_guard lock(m_);
  if (!estop_) throw ServiceError(409, "no emergency stop to reset");
  if (current_) throw ServiceError(409, "the stopped scan is still ending; try again");
  estop_ = false;
  publish_state_locked();
  cv_.notify_all();
  return {{"state", state_locked()}};
}

nlohmann::json Service::home() {
  {
    std::lock_guard lock(m_);
    if (current_ || homing_) throw ServiceError(409, "a scan is running or the gantry is homing");
    if (estop_) throw ServiceError(409, "emergency stop: reset first");
    homing_ = true;  // no scan starts meanwhile
    estop_requested_ = false;
  }
  const hw::Status s = session_->scanner().park([this] { return estop_requested_.load(); });
  {
    std::lock_guard lock(m_);
    homing_ = false;
  }
  cv_.notify_all();
  if (!s) throw ServiceError(s.fault().kind == hw::FaultKind::stopped ? 409 : 500, "homing failed: " + s.fault().describe());
  return {{"homed", true}};
}

nlohmann::json Service::history(const HistoryQuery& q) {
  nlohmann::json a = nlohmann::json::array();
  std::lock_guard lock(m_);
  for (const auto& r : history_->query(q)) a.push_back(to_json(unsaved_.count(r.id) ? unsaved_.at(r.id) : r));
  return {{"scans", a}};
}

fs::path Service::budget_file(const char* ext) const {
  return o_.data / "cache" / (budget_cache_stem(session_->model().checksum_hex(), session_->gantry().config.hash, o_.materials) + ext);
}

nlohmann::json Service::budget() {
  std::lock_guard lock(m_);
  const fs::path json = budget_file(".json");
  if (fs::is_regular_file(fs::symlink_status(json))) return brdf::read_json_for_display(json, "budget cache");
  if (!budget_error_.empty()) throw ServiceError(500, "the budget could not be computed: " + budget_error_);
  const int n_max = BudgetOptions{}.n_max;
  if (!budget_running_) {
    budget_running_ = true;
    budget_rows_done_ = 0;
    budget_started_s_ = wall_s();
    if (budget_thread_.joinable()) budget_thread_.join();
    budget_thread_ = std::thread([this, n_max] {
      try {
        BudgetOptions bo;
        bo.cancelled = [this] { return budget_cancel_.load(); };
        if (session_->plan_cache()) bo.plans = &*session_->plan_cache();  // plans shared with the scans
        // Over the lab's own materials when the service has a --materials folder.
        if (o_.materials) {
          bo.lab = open_material_sample(*o_.materials, bo.materials);
          bo.lab_folder = o_.materials->string();
        }
        bo.on_row = [this, n_max](const BudgetRow& r) {
          double left_s = 0;
          {
            std::lock_guard lock(m_);
            budget_rows_done_ = r.n;
            left_s = (wall_s() - budget_started_s_) / r.n * (n_max - r.n);
          }
          events_.publish("budget", {{"ready", false}, {"rows_done", r.n}, {"n_max", n_max}, {"time_left_s", left_s}});
        };
        const Budget b = compute_budget(session_->gantry(), session_->model(), bo);
        fs::create_directories(o_.data / "cache");
        std::string why;
        if (!budget_plot(b, budget_file(".png"), &why)) spdlog::warn("budget plot: {}", why);
        brdf::write_json(budget_file(".json"), to_json(b));
        std::lock_guard lock(m_);
        budget_running_ = false;
      } catch (const std::exception& e) {
        std::lock_guard lock(m_);
        budget_running_ = false;
        if (!budget_cancel_) budget_error_ = e.what();
      }
      events_.publish("budget", {{"ready", budget_error_.empty()}});
    });
  }
  char note[200];
  if (budget_rows_done_ > 0)
    std::snprintf(note, sizeof note, "computing the budget: n = 1..%d of %d done, about %.0f s left; ask again then", budget_rows_done_,
                  n_max, (wall_s() - budget_started_s_) / budget_rows_done_ * (n_max - budget_rows_done_));
  else
    std::snprintf(note, sizeof note, "computing the budget (n = 1..%d); ask again in a minute", n_max);
  throw ServiceError(202, note);
}

std::optional<ExpectedError> Service::expected_error(int n) const {
  const fs::path json = budget_file(".json");
  if (!fs::is_regular_file(fs::symlink_status(json))) return std::nullopt;
  try {
    const BudgetTable t = budget_table_from_json(brdf::read_json_for_display(json, "budget cache"), json.string());
    if (n < 1 || n > static_cast<int>(t.rows.size())) return std::nullopt;
    const BudgetRow& r = t.rows[static_cast<std::size_t>(n - 1)];
    return ExpectedError{r.expected_mapped_rmse, r.expected_mapped_rmse_se, t.settings.over};
  } catch (const brdf::InputError& e) {
    spdlog::warn("no expected error for the scan's reading: {}", e.what());
    return std::nullopt;
  }
}

fs::path Service::budget_png() {
  {
    std::lock_guard lock(m_);
    const fs::path png = budget_file(".png");
    if (fs::is_regular_file(fs::symlink_status(png))) return png;
  }
  budget();  // 202 while computing
  throw ServiceError(404, "no budget plot (gnuplot missing?); the table is at /api/v1/budget");
}

std::vector<std::string> Service::files(const std::string& id) {
  record_of(id);
  std::vector<std::string> out;
  const fs::path f = folder(id);
  if (!fs::is_directory(fs::symlink_status(f))) throw ServiceError(404, "scan " + id + " has no folder any more (removed from " + (o_.data / "scans").string() + ")");
  for (const auto& e : fs::directory_iterator(f)) {
    if (e.path().filename().string().front() == '.') continue;  // temporaries of a write in progress or killed
    const auto st = fs::symlink_status(e.path());
    if (fs::is_regular_file(st)) out.push_back(e.path().filename().string());
    if (fs::is_directory(st) && e.path().filename() == "frames")
      for (const auto& g : fs::directory_iterator(e.path()))
        if (fs::is_regular_file(fs::symlink_status(g.path()))) out.push_back("frames/" + g.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

fs::path Service::file(const std::string& id, const std::string& name) {
  const auto list = files(id);
  if (std::find(list.begin(), list.end(), name) == list.end())
    throw ServiceError(404, "scan " + id + " has no file \"" + name.substr(0, 128) + "\"");
  return folder(id) / name;
}

void Service::worker() {
  while (true) {
    std::string id;
    {
      std::unique_lock lock(m_);
      while (!stopping_ && (queue_.empty() || estop_ || homing_)) {
        cv_.wait_for(lock, std::chrono::seconds(1));
        last_beat_s_ = wall_s();
      }
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      current_ = id;
      Job& j = jobs_.at(id);
      j.state = j.record.status = ScanState::running;
      j.record.started_at = utc_now_iso();
      put_history(j.record);
      publish_state_locked();
    }
    last_beat_s_ = wall_s();
    try {
      run(id);
    } catch (const std::exception& e) {
      // A fault of the service's own bookkeeping ends the scan, never the service.
      spdlog::critical("scan {}: {}", id, e.what());
      std::lock_guard lock(m_);
      if (auto it = jobs_.find(id); it != jobs_.end()) {
        it->second.record.status = ScanState::failed;
        it->second.record.error = std::string("internal error: ") + e.what();
        it->second.record.ended_at = utc_now_iso();
        put_history(it->second.record);
        jobs_.erase(it);
      }
      current_.reset();
      publish_state_locked();
    }
    last_beat_s_ = wall_s();
  }
}

void Service::run(const std::string& id) {
  ScanRequest req;
  std::shared_ptr<JobControl> control;
  bool resume = false;
  {
    std::lock_guard lock(m_);
    const Job& j = jobs_.at(id);
    req = j.request;
    control = j.control;
    resume = j.resume;
  }
  ScanJobOptions jo;
  jo.scan_id = id;
  jo.folder = folder(id);
  jo.resume = resume;
  jo.expected = [this](int n) { return expected_error(n); };
  jo.on_progress = [&](const ScanProgress& p) {
    last_beat_s_ = wall_s();
    {
      std::lock_guard lock(m_);
      Job& j = jobs_.at(id);
      j.progress = p;
      j.record.samples_done = p.done;
    }
    events_.publish("progress", to_json(p));
  };
  ScanState status = ScanState::failed;
  std::string error;
  std::optional<ScanReport> rep;
  try {
    spdlog::info("scan {} ({}): {} samples{}", id, req.name, req.samples, resume ? ", resumed" : "");
    rep = run_scan_job(*session_, req, *control, jo);
    status = rep->status;
    error = rep->error.value_or("");
  } catch (const std::exception& e) {
    status = ScanState::failed;
    error = e.what();
  }
  spdlog::info("scan {}: {}{}{}", id, state_name(status), error.empty() ? "" : ": ", error);
  std::lock_guard lock(m_);
  Job& j = jobs_.at(id);
  j.state = j.record.status = status;
  j.record.error = error;
  j.record.ended_at = utc_now_iso();
  if (rep) record_report(j.record, rep->json);
  put_history(j.record);
  nlohmann::json ev = to_json(j.record);
  jobs_.erase(id);
  current_.reset();
  events_.publish("scan", ev);
  publish_state_locked();
}

}  // namespace gantry::daemon
