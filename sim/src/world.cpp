#include "sim/world.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "base/checksum.h"
#include "sim/sim_axis.h"

namespace gantry::sim {

SimClock::SimClock(double time_scale) : scale_(time_scale), start_real_s_(hw::steady_now_s()) {}

double SimClock::now_s() const {
  std::lock_guard lock(mutex_);
  if (scale_ > 0) return (hw::steady_now_s() - start_real_s_) / scale_ + t_s_;
  return t_s_;
}

void SimClock::skip(double d) {
  std::lock_guard lock(mutex_);
  t_s_ += d;
}

void SimClock::wait_s(double d) {
  if (!(d > 0)) return;
  if (scale_ > 0 && !skip_) {
    std::this_thread::sleep_for(std::chrono::duration<double>(d * scale_));
    return;
  }
  skip(d);
}

void SimClock::pause_real_s(double real_s) {
  if (!(real_s > 0)) return;
  if (skip_) skip(real_s / scale_);
  else std::this_thread::sleep_for(std::chrono::duration<double>(real_s));
}

namespace {
constexpr long kMaxExactSeed = 1L << 53;  // JSON numbers are doubles: whole numbers are exact up to 2^53
}  // namespace

SimSettings parse_sim_settings(const GantryConfig& config) {
  SimSettings s;
  if (!config.raw.contains("simulation")) return s;
  const ConfigNode n(config.raw["simulation"], config.file, "/simulation");
  n.only_keys({"time_scale", "seed", "light_samples", "aperture_samples", "faults", "peers"});
  // 0 (virtual time) or a real-time scale: below 1e-4 the simulated clock outruns doubles' steps.
  s.time_scale = n.range("time_scale", 0, 0, 10);
  if (s.time_scale != 0 && s.time_scale < 1e-4) n.fail("time_scale", "must be 0 (virtual time) or within [0.0001, 10]");
  s.seed = static_cast<std::uint64_t>(n.integer("seed", 1, 0, kMaxExactSeed));
  s.light_samples = static_cast<int>(n.at_most("light_samples", n.at_least("light_samples", n.number("light_samples", 4), 1), 64));
  s.aperture_samples =
      static_cast<int>(n.at_most("aperture_samples", n.at_least("aperture_samples", n.number("aperture_samples", 2), 1), 64));
  return s;
}

SimWorld::SimWorld(const GantryConfig& config, std::shared_ptr<const brdf::Material> truth,
                   std::unique_ptr<Geometry> physics)
    : config_(config),
      settings_(parse_sim_settings(config)),
      clock_(settings_.time_scale),
      faults_(config, settings_.seed),
      truth_(std::move(truth)),
      physics_(config, std::move(physics)) {
  if (truth_) truth_->prepare();  // the radiance loop is parallel: nothing may fail in it
}

SimWorld::~SimWorld() = default;

void SimWorld::set_material(std::shared_ptr<const brdf::Material> truth) {
  if (truth) truth->prepare();
  std::lock_guard lock(cache_mutex_);
  truth_ = std::move(truth);
  cache_.clear();
}

void SimWorld::attach(SimAxis* axis) { axes_[axis->spec().name] = axis; }
void SimWorld::detach(SimAxis* axis) { axes_.erase(axis->spec().name); }

void SimWorld::follow(const std::string& axis, std::function<std::optional<double>()> read_back) {
  std::lock_guard lock(follow_mutex_);
  followed_[axis] = std::move(read_back);
}

void SimWorld::unfollow_all() {
  std::lock_guard lock(follow_mutex_);
  followed_.clear();
}

bool SimWorld::follows(const std::string& axis) const {
  std::lock_guard lock(follow_mutex_);
  return followed_.count(axis) != 0;
}

AxisValues SimWorld::true_positions() const {
  AxisValues v;
  for (const auto& a : config_.axes) {
    if (const auto it = axes_.find(a.name); it != axes_.end()) {
      v.push_back(it->second->true_position());
      continue;
    }
    std::lock_guard lock(follow_mutex_);
    const auto f = followed_.find(a.name);
    if (f == followed_.end()) {
      // A config whose simulated devices miss an axis is refused when read (peer_set.cpp): a bug here.
      std::fprintf(stderr, "SimWorld: axis %s has no simulated device and is not followed\n", a.name.c_str());
      std::abort();
    }
    if (const auto p = f->second()) last_read_back_[a.name] = *p;
    const auto last = last_read_back_.find(a.name);
    v.push_back(last != last_read_back_.end() ? last->second : a.home_position);
  }
  return v;
}

std::uint64_t SimWorld::noise_seed(std::uint64_t key, bool lit) {
  // The true pose (a pose the axes reach is the same pose at every visit); a dark frame sees none.
  bool every_axis = true;  // a world with a camera alone (tests) has no pose
  for (const auto& a : config_.axes) every_axis = every_axis && (axes_.count(a.name) || follows(a.name));
  const AxisValues pose = lit && every_axis ? true_positions() : AxisValues{};
  std::uint64_t words[4] = {settings_.seed, key, brdf::checksum64(pose.data(), pose.size() * sizeof(double)), 0};
  std::lock_guard lock(noise_mutex_);
  words[3] = noise_draws_[brdf::checksum64(words, 3 * sizeof(std::uint64_t))]++;
  return brdf::checksum64(words, sizeof words);
}

void SimWorld::begin_scan() {
  std::lock_guard lock(noise_mutex_);
  noise_draws_.clear();
}

bool SimWorld::tile_in_view(const AxisValues& pose) const {
  const double p = pose[config_.axis_index(config_.tile.axis)];
  return std::abs(p - config_.tile.in_position) < std::abs(p - config_.tile.out_position);
}

namespace {

// Points on a disc of radius r about c, perpendicular to unit n: the centre for one point, else a
// ring at the radius that halves the disc's area, evenly spaced.
std::vector<Eigen::Vector3d> disc_points(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double r, int count) {
  if (count == 1 || r <= 0) return {c};
  Eigen::Vector3d e1 = n.cross(std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d e2 = n.cross(e1);
  std::vector<Eigen::Vector3d> p;
  const double rr = r / std::sqrt(2.0);
  for (int k = 0; k < count; ++k) {
    const double a = 2 * std::numbers::pi * (k + 0.5) / count;
    p.push_back(c + rr * (std::cos(a) * e1 + std::sin(a) * e2));
  }
  return p;
}

}  // namespace

const std::vector<std::array<float, 3>>& SimWorld::radiance(const Region& r) {
  std::lock_guard lock(cache_mutex_);
  const AxisValues pose = true_positions();
  const bool tile = tile_in_view(pose);
  const brdf::Material* material = tile ? nullptr : truth_.get();
  if (!cache_.empty() && pose == cache_pose_ && r == cache_region_ && material == cache_material_) return cache_;
  const ArmDirections arms = physics_.forward(pose);
  const CameraConfig& cam = config_.camera;
  const CameraPose cp = camera_pose(cam, arms.camera);
  const double dl = config_.light.distance_mm;
  const double aperture_mm = cam.focal_length_mm / (2 * cam.f_number);
  // The pixels a measurement can use (the sample's region of interest on the sensor, 4 pixels beyond
  // the 2 of the measurer's region: the measured pose differs from the true one by a fraction of a
  // pixel) see every light and aperture point; the rest of a driver's larger window (its margin,
  // never measured: docs/drivers.md) only the centres of both, at an eighth of the cost.
  const Region exact = roi_region(cam, config_.sample, cp, 4);
  const int light_points[2] = {1, settings_.light_samples}, aperture_points[2] = {1, settings_.aperture_samples};
  std::vector<Eigen::Vector3d> sources_of[2], apertures_of[2];
  double weight_of[2];
  for (int q = 0; q < 2; ++q) {
    sources_of[q] = disc_points(arms.light * dl, arms.light, config_.light.source_radius_mm, light_points[q]);
    apertures_of[q] = disc_points(cp.position_mm, arms.camera, aperture_mm, aperture_points[q]);
    weight_of[q] = dl * dl / (sources_of[q].size() * apertures_of[q].size());
  }
  const double hw = config_.sample.width_mm / 2, hh = config_.sample.height_mm / 2;
  const TileConfig& tc = config_.tile;
  std::vector<std::array<float, 3>> out(static_cast<std::size_t>(r.width) * r.height);
#pragma omp parallel for schedule(dynamic, 4)
  for (int y = 0; y < r.height; ++y) {
    for (int x = 0; x < r.width; ++x) {
      std::array<double, 3> L{0, 0, 0};
      const int px = r.x + x, py = r.y + y;
      const int q = exact.contains(px, py) ? 1 : 0;
      const auto& sources = sources_of[q];
      const auto& apertures = apertures_of[q];
      const double weight = weight_of[q];
      const auto p = sample_point(cam, cp, px + 0.5, py + 0.5);
      if (p && std::abs(p->x()) <= hw && std::abs(p->y()) <= hh) {
        for (const auto& s : sources) {
          const Eigen::Vector3d toward_light = s - *p;
          const double d2 = toward_light.squaredNorm();
          const Eigen::Vector3d wi = toward_light / std::sqrt(d2);
          if (wi.z() <= 0) continue;
          const double e = wi.z() / d2 * weight;
          for (const auto& a : apertures) {
            const Eigen::Vector3d wo = (a - *p).normalized();
            if (wo.z() <= 0) continue;
            if (!material) {
              const double zo = zenith_rad(wo);
              for (int c = 0; c < 3; ++c) L[c] += tc.brdf(c, zo) * e;
            } else {
              const brdf::Rgb f = material->eval(brdf::from_light_view(wi, wo).hd);
              for (int c = 0; c < 3; ++c) L[c] += std::max(0.0, f[c]) * e;
            }
          }
        }
      }
      out[static_cast<std::size_t>(y) * r.width + x] = {static_cast<float>(L[0]), static_cast<float>(L[1]),
                                                       static_cast<float>(L[2])};
    }
  }
  cache_ = std::move(out);
  cache_pose_ = pose;
  cache_region_ = r;
  cache_material_ = material;
  return cache_;
}

}  // namespace gantry::sim
