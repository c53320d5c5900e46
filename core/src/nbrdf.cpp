#include "brdf/nbrdf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>

#include <nlohmann/json.hpp>

#include "brdf/error.h"
#include "brdf/input_file.h"
#include "brdf/merl_grid.h"

namespace brdf {
namespace {

using Json = nlohmann::json;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& pointer, const std::string& what) {
  throw InputError(path.string() + ": " + (pointer.empty() ? "" : pointer + ": ") + what);
}

const Json& member(const std::filesystem::path& path, const Json& obj, const std::string& pointer,
                   const char* key) {
  if (!obj.is_object() || !obj.contains(key)) fail(path, pointer, std::string("missing field \"") + key + "\"");
  return obj.at(key);
}

int positive_int(const std::filesystem::path& path, const Json& v, const std::string& pointer) {
  if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 4096)
    fail(path, pointer, "expected an integer in [1, 4096], got " + json_excerpt(v));
  return v.get<int>();
}

float finite_float(const std::filesystem::path& path, const Json& v, const std::string& pointer) {
  if (!v.is_number()) fail(path, pointer, "expected a number, got " + json_excerpt(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(path, pointer, "non-finite value");
  // The network runs in float32: a weight beyond it would become infinity (a black rendering).
  if (std::abs(d) > std::numeric_limits<float>::max())
    fail(path, pointer, json_excerpt(v) + " beyond float32 (+-3.4e38)");
  return static_cast<float>(d);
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
  const Json& format = member(path, doc, "", "format");
  if (format != "nbrdf-mlp-1") fail(path, "/format", "expected \"nbrdf-mlp-1\", got " + json_excerpt(format));
  const Json& material = member(path, doc, "", "material");
  if (!material.is_string() || material.get<std::string>().empty())
    fail(path, "/material", "expected a non-empty string");

  NbrdfMaterial m;
  m.name_ = material.get<std::string>();
  const Json& layers = member(path, doc, "", "layers");
  if (!layers.is_array() || layers.empty()) fail(path, "/layers", "expected a non-empty array");
  if (layers.size() > kMaxNbrdfLayers)
    fail(path, "/layers", std::to_string(layers.size()) + " layers, at most " + std::to_string(kMaxNbrdfLayers));
  int expected_in = 6;
  std::size_t weights = 0;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string lp = "/layers/" + std::to_string(l);
    const Json& layer = layers[l];
    const int n_in = positive_int(path, member(path, layer, lp, "in"), lp + "/in");
    const int n_out = positive_int(path, member(path, layer, lp, "out"), lp + "/out");
    if (n_in != expected_in)
      fail(path, lp + "/in", "expected " + std::to_string(expected_in) + " (previous layer's output), got " +
                                 std::to_string(n_in));
    weights += static_cast<std::size_t>(n_in) * static_cast<std::size_t>(n_out);
    if (weights > kMaxNbrdfWeights)
      fail(path, lp, "the network reaches " + std::to_string(weights) + " weights here, at most " +
                         std::to_string(kMaxNbrdfWeights) + " (decoding costs one multiply-add per weight and cell)");
    const bool last = l + 1 == layers.size();
    const std::string act = member(path, layer, lp, "activation").is_string()
                                ? layer.at("activation").get<std::string>()
                                : std::string();
    const std::string want_act = last ? "exp_minus_one" : "relu";
    if (act != want_act)
      fail(path, lp + "/activation", "expected \"" + want_act + "\", got " + json_excerpt(layer.at("activation")));
    if (last && n_out != 3) fail(path, lp + "/out", "the output layer must have 3 units (RGB), got " +
                                                        std::to_string(n_out));
    Layer L;
    L.relu = !last;
    L.kernel_t.resize(n_out, n_in);
    L.bias.resize(n_out);
    const Json& k = member(path, layer, lp, "kernel_in_by_out");
    if (!k.is_array() || k.size() != static_cast<std::size_t>(n_in))
      fail(path, lp + "/kernel_in_by_out", "expected " + std::to_string(n_in) + " rows");
    for (int r = 0; r < n_in; ++r) {
      const std::string rp = lp + "/kernel_in_by_out/" + std::to_string(r);
      if (!k[r].is_array() || k[r].size() != static_cast<std::size_t>(n_out))
        fail(path, rp, "expected " + std::to_string(n_out) + " values");
      for (int c = 0; c < n_out; ++c) L.kernel_t(c, r) = finite_float(path, k[r][c], rp + "/" + std::to_string(c));
    }
    const Json& b = member(path, layer, lp, "bias");
    if (!b.is_array() || b.size() != static_cast<std::size_t>(n_out))
      fail(path, lp + "/bias", "expected " + std::to_string(n_out) + " values");
    for (int c = 0; c < n_out; ++c) L.bias(c) = finite_float(path, b[c], lp + "/bias/" + std::to_string(c));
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
