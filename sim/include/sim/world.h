#pragma once
// The simulated gantry's physical world: a virtual clock, the axes' true positions, the light's output
// and the radiance that reaches each sensor pixel. Devices (sim_axis.h, sim_camera.h, sim_light.h)
// register with it; the camera images the flat sample (or the white tile when the tile slide is in)
// from the pose forward kinematics gives for the axes' true positions.
//
// Radiance of the pixel seeing sample point p (docs/simulation.md):
//   L(p) = 1/(K M) sum_k sum_m f_r(w_i(p, s_k), w_o(p, a_m)) E_k(p),   E_k = I (w_i . n) / |s_k - p|^2,
// with s_k K points on the emitting disc (finite solid angle of the light), a_m M points on the lens
// aperture (finite solid angle of the camera), and I set so that E = 1 at the sample centre under
// normal incidence (radiance per unit light output).
#include <array>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "brdf/material.h"
#include "gantry/camera_model.h"
#include "gantry/config.h"
#include "gantry/hw/clock.h"
#include "gantry/kinematics.h"
#include "sim/faults.h"

namespace gantry::sim {

class SimAxis;

// The simulation's time. time_scale 0: virtual time that advances only by the durations waited for
// (instant, deterministic). time_scale > 0: time runs by itself at 1 / time_scale times real time, so
// that protocol peers and drivers on their own threads see moves progress while they poll.
//
// Skipping waits (time_scale > 0 only): a wait, and a poll's pause, moves the clock forward at once
// instead of sleeping, and every thread sees that time pass; between them time still runs at
// 1 / time_scale, so a thread waiting on another's progress still sees it come. For a batch job whose
// one thread does the waiting, with every device on a peer of this clock (a dry run); not where several
// threads wait (the service: each would push the clock) or a device keeps a clock of its own.
class SimClock final : public hw::Clock {
 public:
  explicit SimClock(double time_scale);
  double now_s() const override;
  void wait_s(double duration_s) override;
  void pause_real_s(double real_s) override;
  double time_scale() const { return scale_; }
  void skip_waits(bool on) { skip_ = on && scale_ > 0; }

 private:
  void skip(double duration_s);

  double scale_;
  double start_real_s_;
  std::atomic<bool> skip_{false};
  mutable std::mutex mutex_;
  double t_s_ = 0;      // virtual time; with time_scale > 0, the time skipped so far
};

// Simulation-wide settings from /simulation (docs/gantry-config.md).
struct SimSettings {
  double time_scale = 0;   // real seconds per simulated second (0 = instant, virtual time)
  std::uint64_t seed = 1;
  int light_samples = 4;   // points on the emitting disc
  int aperture_samples = 2;
};

SimSettings parse_sim_settings(const GantryConfig& config);

class SimWorld {
 public:
  // `physics` overrides the configured geometry for the world's own FK (tests of miswiring).
  SimWorld(const GantryConfig& config, std::shared_ptr<const brdf::Material> truth,
           std::unique_ptr<Geometry> physics = nullptr);
  ~SimWorld();

  const GantryConfig& config() const { return config_; }
  const SimSettings& settings() const { return settings_; }
  SimClock& clock() { return clock_; }
  FaultPlan& faults() { return faults_; }

  void set_material(std::shared_ptr<const brdf::Material> truth);
  const brdf::Material& material() const { return *truth_; }

  void attach(SimAxis* axis);
  void detach(SimAxis* axis);
  // Hardware in the loop: an axis the simulation does not move but follows. Its position is what
  // `read_back` returns (the driver of a real or foreign drive, in the axis's unit); when a read
  // fails, the last position read stands. unfollow_all() before the drivers go.
  void follow(const std::string& axis, std::function<std::optional<double>()> read_back);
  void unfollow_all();
  bool follows(const std::string& axis) const;
  // The light's relative output now (0 when off or failed), set by the simulated light.
  void set_light_output(std::function<double()> output) { light_output_ = std::move(output); }
  double light_output() const { return light_output_ ? light_output_() : 0.0; }

  // True axis positions (not the encoder read-back), in /axes order.
  AxisValues true_positions() const;
  // Whether the tile slide covers the sample at these (true) positions.
  bool tile_in_view(const AxisValues& pose) const;
  // The noise of a simulated measurement follows what is measured, not when: a frame's noise is drawn
  // from (seed, `key`: exposure, gain, region, format and lamp state; the true pose when `lit`, since
  // a dark frame is the same wherever the axes are; and how many frames of that kind this scan took
  // before). begin_scan() starts the count again, so a scan resumed in a new process measures its
  // remaining poses, and takes its dark frames and calibration, with the noise the uninterrupted scan had.
  std::uint64_t noise_seed(std::uint64_t key, bool lit);
  void begin_scan();

  // Radiance per unit light output at each pixel of region r, RGB, for the current true pose.
  // Cached: the same pose and region give the stored image.
  const std::vector<std::array<float, 3>>& radiance(const Region& r);

 private:
  const GantryConfig& config_;
  SimSettings settings_;
  SimClock clock_;
  FaultPlan faults_;
  std::shared_ptr<const brdf::Material> truth_;
  Kinematics physics_;
  std::map<std::string, SimAxis*> axes_;
  mutable std::mutex follow_mutex_;
  std::map<std::string, std::function<std::optional<double>()>> followed_;
  mutable std::map<std::string, double> last_read_back_;
  std::function<double()> light_output_;
  std::mutex noise_mutex_;
  std::map<std::uint64_t, std::uint64_t> noise_draws_;
  std::mutex cache_mutex_;
  AxisValues cache_pose_;
  Region cache_region_;
  const brdf::Material* cache_material_ = nullptr;
  std::vector<std::array<float, 3>> cache_;
};

}  // namespace gantry::sim
