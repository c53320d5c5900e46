#include "brdf/nbrdf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>
#include <initializer_list>

#include <nlohmann/json.hpp>

#include "base/config_node.h"
#include "base/error.h"
#include "base/input_file.h"
#include "brdf/merl_grid.h"

namespace brdf {
namespace {

using Json = nlohmann::json;

// A member the format requires: "FILE: POINTER: missing field \"KEY\"" when absent.
void require(const gantry::ConfigNode& n, std::initializer_list<const char*> keys) {
  if (!n.json().is_object()) n.fail("", "must be an object");
  for (const char* key : keys)
    if (!n.has(key)) throw InputError(n.file() + ": " + (n.pointer().empty() ? "" : n.pointer() + ": ") + "missing field \"" + key + "\"");
}

// Entry c of a numeric array: finite and within float32, which the network runs in (a weight beyond it
// would become infinity: a black rendering).
float weight(const gantry::ConfigNode& array, std::size_t c) {
  const Json& v = array.json()[c];
  if (!v.is_number()) array.fail(std::to_string(c), json_excerpt(v) + " is not a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) array.fail(std::to_string(c), "a non-finite value");
  if (std::abs(d) > std::numeric_limits<float>::max())
    array.fail(std::to_string(c), json_excerpt(v) + " beyond float32 (+-3.4e38)");
  return static_cast<float>(d);
}

// A layer's kernel (n_in rows of n_out weights), transposed, and its bias.
void read_weights(const gantry::ConfigNode& layer, int n_in, int n_out, Eigen::MatrixXf& kernel_t, Eigen::VectorXf& bias) {
  kernel_t.resize(n_out, n_in);
  bias.resize(n_out);
  const gantry::ConfigNode k = layer.child("kernel_in_by_out");
  if (k.size() != static_cast<std::size_t>(n_in)) layer.fail("kernel_in_by_out", "must have " + std::to_string(n_in) + " rows");
  for (int r = 0; r < n_in; ++r) {
    const gantry::ConfigNode row = k.at(static_cast<std::size_t>(r));
    if (row.size() != static_cast<std::size_t>(n_out)) k.fail(std::to_string(r), "must have " + std::to_string(n_out) + " values");
    for (int c = 0; c < n_out; ++c) kernel_t(c, r) = weight(row, static_cast<std::size_t>(c));
  }
  const gantry::ConfigNode b = layer.child("bias");
  if (b.size() != static_cast<std::size_t>(n_out)) layer.fail("bias", "must have " + std::to_string(n_out) + " values");
  for (int c = 0; c < n_out; ++c) bias(c) = weight(b, static_cast<std::size_t>(c));
}

// The network inputs of every MERL cell, computed once.
const std::vector<std::array<float, 6>>& grid_features() {
  static const std::vector<std::array<float, 6>> f = [] {
    std::vector<std::array<float, 6>> m(merl::kCells);
    for (std::size_t l = 0; l < merl::kCells; ++l) m[l] = NbrdfMaterial::features(merl::cell_angles(merl::cell_of(l)));
    return m;
  }();
  return f;
}

}  // namespace

std::array<float, 6> NbrdfMaterial::features(const HalfDiff& hd) {
  const double sd = std::sin(hd.theta_d_rad);
  return {static_cast<float>(std::sin(hd.theta_h_rad)), 0.0f, static_cast<float>(std::cos(hd.theta_h_rad)),
          static_cast<float>(sd * std::cos(hd.phi_d_rad)), static_cast<float>(sd * std::sin(hd.phi_d_rad)),
          static_cast<float>(std::cos(hd.theta_d_rad))};
}

NbrdfMaterial NbrdfMaterial::load(const std::filesystem::path& path) {
  return parse(read_input_file(path, kMaxJsonBytes, "NBRDF file"), path);
}

NbrdfMaterial NbrdfMaterial::parse(const std::string& text, const std::filesystem::path& path) {
  const Json doc = parse_json_input(text, path.string());
  const gantry::ConfigNode root(doc, path.string());
  require(root, {"format", "material", "layers"});
  if (root.string("format") != "nbrdf-mlp-1") root.fail("format", "must be \"nbrdf-mlp-1\"");
  NbrdfMaterial m;
  m.name_ = root.string("material");
  if (m.name_.empty()) root.fail("material", "must not be empty");
  const gantry::ConfigNode layers = root.child("layers");
  if (layers.size() == 0) root.fail("layers", "must be a non-empty array");
  if (layers.size() > kMaxNbrdfLayers)
    throw InputError(path.string() + ": /layers: " + std::to_string(layers.size()) + " layers, at most " + std::to_string(kMaxNbrdfLayers));
  int expected_in = 6;
  std::size_t weights = 0;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const gantry::ConfigNode layer = layers.at(l);
    require(layer, {"in", "out", "activation", "kernel_in_by_out", "bias"});
    const int n_in = static_cast<int>(layer.integer("in", 1, 4096));
    const int n_out = static_cast<int>(layer.integer("out", 1, 4096));
    if (n_in != expected_in) layer.fail("in", "must be " + std::to_string(expected_in) + " (the previous layer's output)");
    weights += static_cast<std::size_t>(n_in) * static_cast<std::size_t>(n_out);
    if (weights > kMaxNbrdfWeights)
      throw InputError(path.string() + ": " + layer.pointer() + ": the network reaches " + std::to_string(weights) +
                       " weights here, at most " + std::to_string(kMaxNbrdfWeights) +
                       " (decoding costs one multiply-add per weight and cell)");
    const bool last = l + 1 == layers.size();
    const std::string want_act = last ? "exp_minus_one" : "relu";
    if (layer.string("activation") != want_act) layer.fail("activation", "must be \"" + want_act + "\"");
    if (last && n_out != 3) layer.fail("out", "the output layer must have 3 units (RGB)");
    Layer L;
    L.relu = !last;
    read_weights(layer, n_in, n_out, L.kernel_t, L.bias);
    m.max_units_ = std::max<Eigen::Index>({m.max_units_, n_in, n_out});
    m.layers_.push_back(std::move(L));
    expected_in = n_out;
  }
  return m;
}

// Lane-innermost so that the compiler vectorises across inputs. eval() (one lane) and decode() (64)
// agree to float rounding: the compiler may contract a lane's multiply-adds differently.
template <int Lanes>
void NbrdfMaterial::forward(const float* x, float* y, float* scratch) const {
  float* a = scratch;
  float* z = a + max_units_ * Lanes;
  std::copy(x, x + layers_.front().kernel_t.cols() * Lanes, a);
  for (const Layer& L : layers_) {
    const Eigen::Index n_out = L.kernel_t.rows(), n_in = L.kernel_t.cols();
    for (Eigen::Index o = 0; o < n_out; ++o) {
      float acc[Lanes];
      for (int q = 0; q < Lanes; ++q) acc[q] = L.bias(o);
      for (Eigen::Index i = 0; i < n_in; ++i) {
        const float w = L.kernel_t(o, i);
        const float* ai = a + i * Lanes;
        for (int q = 0; q < Lanes; ++q) acc[q] += w * ai[q];
      }
      float* zo = z + o * Lanes;
      if (L.relu)
        for (int q = 0; q < Lanes; ++q) zo[q] = std::max(acc[q], 0.0f);
      else
        for (int q = 0; q < Lanes; ++q) zo[q] = std::max(std::expm1(acc[q]), 0.0f);  // exp(v) - 1 without cancellation
    }
    std::swap(a, z);
  }
  std::copy(a, a + 3 * Lanes, y);
}

// One direction through a one-lane pass: the 64-lane block would compute 63 unused lanes.
Rgb NbrdfMaterial::eval(const HalfDiff& hd) const {
  const std::array<float, 6> x = features(hd);
  float y[3];
  constexpr Eigen::Index kStackUnits = 256;
  float stack[2 * kStackUnits];
  std::vector<float> heap;
  float* scratch = stack;
  if (max_units_ > kStackUnits) {
    heap.resize(2 * max_units_);
    scratch = heap.data();
  }
  forward<1>(x.data(), y, scratch);
  return {y[0], y[1], y[2]};
}

void NbrdfMaterial::decode(std::span<const std::uint32_t> cells, float* out) const {
  const auto& grid = grid_features();
  const std::size_t n = cells.size();
  float x[6 * kLanes], y[3 * kLanes];
  std::vector<float> scratch(2 * max_units_ * kLanes);
  for (std::size_t s = 0; s < n; s += kLanes) {
    const std::size_t b = std::min<std::size_t>(kLanes, n - s);
    for (std::size_t q = 0; q < kLanes; ++q) {
      const float* f = grid[cells[s + std::min(q, b - 1)]].data();
      for (int i = 0; i < 6; ++i) x[i * kLanes + q] = f[i];
    }
    forward<kLanes>(x, y, scratch.data());
    for (int c = 0; c < 3; ++c)
      for (std::size_t q = 0; q < b; ++q) out[c * n + s + q] = y[c * kLanes + q];
  }
}

}  // namespace brdf
