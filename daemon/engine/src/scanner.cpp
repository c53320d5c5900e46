#include "gantryd/engine/scanner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <spdlog/spdlog.h>

#include "gantry/motion.h"

namespace gantry::daemon {
namespace {

std::vector<hw::Axis*> raw(const std::vector<std::unique_ptr<hw::Axis>>& v) {
  std::vector<hw::Axis*> r;
  for (const auto& a : v) r.push_back(a.get());
  return r;
}

}  // namespace

brdf::HalfDiff measured_direction(const Kinematics& k, const AxisValues& axes) {
  const ArmDirections a = k.forward(axes);
  return brdf::from_light_view(a.light, a.camera).hd;
}

std::optional<AxisValues> white_tile_pose(const PosePlanner& planner, const GantryConfig& g, const AxisValues& here) {
  const ArmDirections a{direction_from_angles(g.tile.light_zenith_rad, 0), direction_from_angles(g.tile.camera_zenith_rad, std::numbers::pi)};
  auto cands = planner.candidates_for(a, true);
  const int tile = g.axis_index(g.tile.axis);
  std::optional<AxisValues> best;
  double best_t = std::numeric_limits<double>::infinity();
  // A pose whose direct path is not clear only when none is (the controller then moves one arm
  // first, or refuses).
  constexpr double kPathPenalty_s = 1e6;
  for (auto& c : cands) {
    c.axes[tile] = g.tile.in_position;
    const bool clear = planner.constraints().check_path(here, c.axes).ok;
    const double t = move_time_s(g, here, c.axes) + (clear ? 0 : kPathPenalty_s);
    if (t < best_t) {
      best_t = t;
      best = c.axes;
    }
  }
  return best;
}

AxisValues white_tile_out(const GantryConfig& g, AxisValues pose) {
  pose[g.axis_index(g.tile.axis)] = g.tile.out_position;
  return pose;
}

double white_tile_time_s(const PosePlanner& planner, const GantryConfig& g, const AxisValues& here) {
  const auto tile = white_tile_pose(planner, g, here);
  if (!tile) return 0;
  return move_time_s(g, here, *tile) + move_time_s(g, *tile, white_tile_out(g, *tile)) + 2 * g.measurement.settle_s +
         g.measurement.planning_exposure_s;
}

Scanner::Scanner(const PosePlanner& planner, Devices& devices)
    : planner_(planner),
      k_(planner.constraints().kinematics()),
      g_(k_.config()),
      d_(devices),
      motion_(planner.constraints(), raw(devices.axes), *devices.clock),
      measurer_(k_.config(), k_, *devices.camera, *devices.clock) {}

hw::Result<hw::LightState> Scanner::light_state() {
  auto st = d_.light->state();
  if (!st && st.fault().kind == hw::FaultKind::disconnected) {
    if (auto s = d_.light->connect(); !s) return s.fault();
    st = d_.light->state();
  }
  if (st && !st->lamp_ok) return hw::Fault{hw::FaultKind::alarm, "light", "lamp failure: " + st->fault_text};
  return st;
}

hw::Status Scanner::connect() {
  if (auto s = motion_.connect(); !s) return s;
  if (auto s = d_.light->connect(); !s) return s;
  return measurer_.configure();
}

Scanner::Preparation Scanner::preparation_estimate() {
  Preparation e;
  e.homing_s = motion_.homing_estimate_s();
  const bool relight = !measurer_.has_dark();
  if (relight) e.dark_s = measurer_.dark_estimate_s();
  const auto st = d_.light->state();
  const double on_time_s = st && st->on && !relight ? st->on_time_s : 0;
  e.warmup_s = std::max(0.0, g_.light.warmup_s - on_time_s);
  if (relight || !st || !st->on || !calibration_valid(*st)) {
    auto here = motion_.positions();
    e.calibration_s = white_tile_time_s(planner_, g_, here ? here.value() : k_.home());
  }
  return e;
}

hw::Status Scanner::prepare(ScanResult& r, const ScanHooks& hooks) {
  hw::Clock& clock = *d_.clock;
  if (auto s = connect(); !s) return s;
  Preparation left = preparation_estimate();
  const auto tell = [&](const char* step, double step_left_s) {
    if (hooks.on_step) hooks.on_step(step, step_left_s, left.total_s());
  };
  tell("homing", left.homing_s);
  double t = clock.now_s();
  if (auto s = motion_.home(&r.motion); !s) return s;
  r.homing_s = clock.now_s() - t;
  left.homing_s = 0;
  if (!measurer_.has_dark()) {
    tell("dark frames", left.dark_s);
    t = clock.now_s();
    auto st = light_state();
    if (!st) return st.status();
    if (st->on) {
      if (auto s = d_.light->set_on(false); !s) return s;
      calibration_.reset();
    }
    if (auto s = measurer_.measure_dark(); !s) return s;
    r.dark_s = clock.now_s() - t;
    left.dark_s = 0;
  }
  auto st = light_state();
  if (!st) return st.status();
  if (!st->on) {
    if (auto s = d_.light->set_on(true); !s) return s;
    st = light_state();
    if (!st) return st.status();
  }
  if (st->on_time_s < g_.light.warmup_s) {
    r.warmup_s = g_.light.warmup_s - st->on_time_s;
    return warm_up(r.warmup_s, left, hooks);
  }
  return {};
}

hw::Status Scanner::warm_up(double warmup_s, Preparation& left, const ScanHooks& hooks) {
  // A progress report every 5 s of gantry time; a stop is seen within one step.
  constexpr double kStep_s = 5;
  double waited_s = 0;
  while (waited_s < warmup_s) {
    left.warmup_s = warmup_s - waited_s;
    if (hooks.on_step) hooks.on_step("lamp warm-up", left.warmup_s, left.total_s());
    if (hooks.stop_requested && hooks.stop_requested())
      return hw::Fault{hw::FaultKind::stopped, "scan", "stopped during the lamp's warm-up"};
    const double dt = std::min(kStep_s, warmup_s - waited_s);
    d_.clock->wait_s(dt);
    waited_s += dt;
  }
  left.warmup_s = 0;
  return {};
}

bool Scanner::calibration_valid(const hw::LightState& light) const {
  hw::Clock& clock = *d_.clock;
  const double on_since = clock.now_s() - light.on_time_s;
  // The same switch-on when the on-times agree to within what controllers report (0.1 s steps,
  // read a moment apart); a new switch-on restarts the on-time from 0.
  constexpr double kSameSwitchOn_s = 1.0;
  return calibration_ && clock.now_s() - calibration_->time_s <= g_.tile.max_age_s &&
         std::abs(calibration_->light_on_since_s - on_since) < kSameSwitchOn_s;
}

hw::Status Scanner::ensure_calibration(ScanResult& r, const hw::LightState& light) {
  hw::Clock& clock = *d_.clock;
  if (calibration_valid(light)) return {};
  const double on_since = clock.now_s() - light.on_time_s;
  if (on_stage_) on_stage_("calibrating");
  const double t0 = clock.now_s();
  auto here = motion_.positions();
  if (!here) return here.status();
  const auto best = white_tile_pose(planner_, g_, here.value());
  if (!best)
    return hw::Fault{hw::FaultKind::invalid_argument, "planner",
                     "the white-tile calibration geometry (/white_tile light_zenith_deg, camera_zenith_deg) is unreachable"};
  if (auto s = motion_.move_to(*best, &r.motion); !s) return s;
  auto back = motion_.positions();
  if (!back) return back.status();
  auto sig = measurer_.measure(back.value());
  if (!sig) return sig.status();
  r.exposure_s += sig->exposure_time_s;
  const ArmDirections reached = k_.forward(back.value());
  auto cal = calibrate(sig.value(), g_.tile, zenith_rad(reached.light), zenith_rad(reached.camera));
  if (!cal) return cal.status();
  Calibration c = cal.value();
  c.time_s = clock.now_s();
  c.light_on_since_s = on_since;
  calibration_ = c;
  r.calibration = c;
  ++r.calibrations_done;
  // Slide the tile out again before the sample is measured (from the planned pose: read-back values
  // may sit a positioning error outside a soft limit).
  if (auto s = motion_.move_to(white_tile_out(g_, *best), &r.motion); !s) return s;
  r.calibration_s += clock.now_s() - t0;
  return {};
}

hw::Result<ScanSample> Scanner::measure_pose(const PlannedPose& p, const Plan& plan, ScanResult& r) {
  hw::Clock& clock = *d_.clock;
  const double t0 = clock.now_s();
  std::vector<AxisValues> waypoints = motion_.trail();
  for (const PlannedPose& q : plan.poses) waypoints.push_back(q.pose.axes);
  const hw::Status moved = motion_.move_via(p.pose.axes, waypoints, &r.motion);
  if (!moved) return moved.fault();
  ScanSample smp;
  smp.move_time_s = clock.now_s() - t0;
  r.move_s += smp.move_time_s;
  auto back = motion_.positions();
  if (!back) return back.fault();
  auto sig = measurer_.measure(back.value());
  if (!sig) return sig.fault();
  r.exposure_s += sig->exposure_time_s;
  const ArmDirections reached = k_.forward(back.value());
  smp.index = p.index;
  smp.planned = p.direction;
  smp.measured = brdf::from_light_view(reached.light, reached.camera).hd;
  smp.planned_axes = p.pose.axes;
  smp.read_back = back.value();
  smp.swapped = p.pose.swapped;
  smp.signal = sig.value();
  smp.value = to_reflectance(smp.signal, *calibration_, zenith_rad(reached.light));
  return smp;
}

std::optional<Scanner::StepError> Scanner::ready_to_measure(ScanResult& r, const std::string& what) {
  auto light = light_state();
  if (!light) return StepError{light.status(), what};
  if (auto s = ensure_calibration(r, *light); !s) return StepError{s, "white-tile calibration"};
  return std::nullopt;
}

void Scanner::stage(const char* name) const {
  if (on_stage_) on_stage_(name);
}

std::optional<Scanner::StepError> Scanner::measure_poses(const Plan& plan, const ScanHooks& hooks, ScanResult& r, int& done) {
  const int total = static_cast<int>(plan.poses.size());
  for (const PlannedPose& p : plan.poses) {
    if (hooks.done.count(p.index)) continue;
    if (hooks.enough && hooks.enough()) {
      r.ended_early = true;
      break;
    }
    if (hooks.before_pose && !hooks.before_pose(done, total, p))
      return StepError{hw::Fault{hw::FaultKind::stopped, "scan", "stopped before sample " + std::to_string(done + 1) + " of " +
                                                                     std::to_string(total)},
                       "scan"};
    if (auto e = ready_to_measure(r, "sample " + std::to_string(r.samples.size()))) return e;
    stage("measuring");
    // Through the plan's poses when the direct move is refused: after a resume the gantry starts from
    // home or the white tile, not from the tour's previous pose.
    auto smp = measure_pose(p, plan, r);
    // A sample the measurement cannot use (too few unsaturated region-of-interest pixels even at the
    // shortest exposure: stray light, a glint) is measured once more before the scan gives up on it.
    if (!smp && smp.status().fault().device == "measurement" && smp.status().fault().kind == hw::FaultKind::failed) {
      spdlog::warn("sample {}: {}; measuring it once more", p.index, smp.status().fault().describe());
      ++r.measurements_retried;
      if (auto e = ready_to_measure(r, "sample " + std::to_string(r.samples.size()))) return e;
      smp = measure_pose(p, plan, r);
    }
    if (!smp) return StepError{smp.status(), "sample " + std::to_string(r.samples.size())};
    r.samples.push_back(smp.value());
    ++done;
    if (hooks.on_sample) hooks.on_sample(r.samples.back());
  }
  return std::nullopt;
}

std::optional<Scanner::StepError> Scanner::measure_again(const Plan& plan, const ScanHooks& hooks, ScanResult& r, int done) {
  const int total = static_cast<int>(plan.poses.size());
  const std::vector<int> again = hooks.remeasure();
  std::set<int> measured_again;
  for (const PlannedPose& p : plan.poses) {
    if (std::find(again.begin(), again.end(), p.index) == again.end() || !measured_again.insert(p.index).second) continue;
    if (hooks.before_pose && !hooks.before_pose(done, total, p))
      return StepError{hw::Fault{hw::FaultKind::stopped, "scan", "stopped before measuring sample " + std::to_string(p.index) +
                                                                     " once more"},
                       "scan"};
    if (auto e = ready_to_measure(r, "measuring sample " + std::to_string(p.index) + " once more")) return e;
    stage("measuring");
    auto smp = measure_pose(p, plan, r);
    if (!smp) return StepError{smp.status(), "measuring sample " + std::to_string(p.index) + " once more"};
    ScanSample second = std::move(smp).value();
    second.attempt = 2;
    r.samples.push_back(std::move(second));
    if (hooks.on_sample) hooks.on_sample(r.samples.back());
  }
  return std::nullopt;
}

ScanResult Scanner::run(const Plan& plan, const ScanHooks& hooks) {
  ScanResult r;
  hw::Clock& clock = *d_.clock;
  const double start = clock.now_s();
  const int homing_runs = motion_.homing_runs();
  motion_.set_stop_request(hooks.stop_requested);
  motion_.restart_trail();
  on_stage_ = hooks.on_stage;
  auto finish = [&] {
    motion_.set_stop_request({});
    on_stage_ = {};
    // The camera streams only while a scan measures: between scans nothing holds the link or the
    // camera busy (the simulation's GigE camera spends a fifth of a core while it streams).
    if (const auto s = d_.camera->standby(); !s) spdlog::warn("after the scan: camera: {}", s.fault().describe());
    r.total_s = clock.now_s() - start;
    r.homing_runs = motion_.homing_runs() - homing_runs;
    r.frames_retried = measurer_.frames_retried();
    return r;
  };
  auto fail = [&](const StepError& e) {
    r.stopped = e.status.fault().kind == hw::FaultKind::stopped;
    r.error = e.what + ": " + e.status.fault().describe();
    motion_.set_stop_request({});
    // Every axis that still answers is stopped; one that does not is named beside the error.
    if (const auto stopped = motion_.stop_all(); !stopped) *r.error += "; stopping the axes: " + stopped.fault().describe();
    return finish();
  };
  stage("preparing");
  if (auto s = prepare(r, hooks); !s) return fail({s, "preparing the scan"});
  int done = 0;
  for (const PlannedPose& p : plan.poses)
    if (hooks.done.count(p.index)) ++done;
  if (auto e = measure_poses(plan, hooks, r, done)) return fail(*e);
  if (!r.ended_early && hooks.remeasure)
    if (auto e = measure_again(plan, hooks, r, done)) return fail(*e);
  stage("parking");
  if (auto s = park_along(plan); !s) return fail({s, "returning home"});
  return finish();
}

hw::Status Scanner::park(std::function<bool()> stop_requested) {
  // Inside a scan (no argument) the scan's own stop request stays.
  const bool own = static_cast<bool>(stop_requested);
  if (own) motion_.set_stop_request(std::move(stop_requested));
  hw::Status s = motion_.connect();
  if (s) s = motion_.home();
  if (s) s = motion_.move_to(k_.home());
  if (own) motion_.set_stop_request({});
  return s;
}

hw::Status Scanner::park_along(const Plan& plan) {
  std::vector<AxisValues> waypoints = motion_.trail();
  for (const PlannedPose& p : plan.poses) waypoints.push_back(p.pose.axes);
  hw::Status s = motion_.connect();
  if (s) s = motion_.home();
  if (s) s = motion_.move_via(k_.home(), waypoints);
  return s;
}

}  // namespace gantry::daemon
