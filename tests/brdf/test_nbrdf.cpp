#include <catch2/catch.hpp>

#include <fstream>

#include "base/units.h"
#include "base/error.h"
#include "brdf/merl_grid.h"
#include "brdf/nbrdf.h"
#include "scratch.h"
#include "shared_data.h"

namespace fs = std::filesystem;

TEST_CASE("NBRDF evaluation matches check-values.json to 1e-4 relative", "[nbrdf]") {
  const auto doc = test::read_json(test::shared_data() / "nbrdf" / "check-values.json");
  const double tol = doc.at("tolerance_relative").get<double>();
  REQUIRE(tol <= 1e-4);
  std::map<std::string, brdf::NbrdfMaterial> cache;
  int checked = 0;
  for (const auto& v : doc.at("values")) {
    const std::string name = v.at("material");
    if (!cache.count(name)) cache.emplace(name, brdf::NbrdfMaterial::load(test::nbrdf_dir() / (name + ".json")));
    const brdf::HalfDiff hd{v.at("theta_h_deg").get<double>() * brdf::kRadPerDeg, v.at("theta_d_deg").get<double>() * brdf::kRadPerDeg,
                            v.at("phi_d_deg").get<double>() * brdf::kRadPerDeg};
    const auto rgb = cache.at(name).eval(hd);
    for (int c = 0; c < 3; ++c) {
      const double want = v.at("rgb")[c].get<double>();
      CAPTURE(name, v.dump(), c, rgb[c]);
      // The reference values are float32 exp(v) - 1, quantised to one float ulp at 1.0 (1.19e-7 /sr);
      // below 1e-3 /sr that quantisation, not the network, limits the agreement (docs/model.md).
      CHECK(std::abs(rgb[c] - want) <= tol * std::abs(want) + 2.0 * 1.1920929e-7);
      if (std::abs(want) > 1e-3) CHECK(std::abs(rgb[c] - want) <= tol * std::abs(want));
      ++checked;
    }
  }
  CHECK(checked >= 18);
}

TEST_CASE("Decoding onto the grid equals per-direction evaluation", "[nbrdf]") {
  const auto m = brdf::NbrdfMaterial::load(test::nbrdf_dir() / "gold-metallic-paint.json");
  CHECK(m.name() == "gold-metallic-paint");
  std::vector<std::uint32_t> cells;
  for (std::uint32_t l = 0; l < brdf::merl::kCells; l += 1013) cells.push_back(l);
  std::vector<float> out(3 * cells.size());
  m.decode(cells, out.data());
  // eval() runs one lane, decode() 64: the compiler contracts their float multiply-adds differently
  // (at -O3), so they agree to the network's float rounding, not bit for bit. Over every 7th cell of the
  // 100 MERL materials the largest difference is 0.55 of this bound (as check-values: 1e-4 relative).
  for (std::size_t q = 0; q < cells.size(); ++q) {
    const auto v = m.eval(brdf::merl::cell_angles(brdf::merl::cell_of(cells[q])));
    for (int c = 0; c < 3; ++c) {
      REQUIRE(out[c * cells.size() + q] == Approx(v[c]).epsilon(1e-4).margin(1e-6));
      REQUIRE(out[c * cells.size() + q] >= 0.0f);
    }
  }
}

TEST_CASE("Malformed NBRDF files name the JSON pointer", "[nbrdf]") {
  const auto dir = test::scratch_folder("gantry-test", "nbrdf");
  auto doc = test::read_json(test::nbrdf_dir() / "blue-acrylic.json");
  auto expect = [&](nlohmann::json j, const std::string& what) {
    const fs::path p = dir / "bad.json";
    std::ofstream(p) << j.dump();
    try {
      brdf::NbrdfMaterial::load(p);
      FAIL("accepted: " << what);
    } catch (const brdf::InputError& e) {
      CAPTURE(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
      CHECK(std::string(e.what()).find("bad.json") != std::string::npos);
    }
  };
  auto j = doc;
  j["format"] = "nbrdf-mlp-2";
  expect(j, "/format");
  j = doc;
  j["layers"][1]["kernel_in_by_out"][3].erase(0);
  expect(j, "/layers/1/kernel_in_by_out/3");
  j = doc;
  j["layers"][2]["activation"] = "relu";
  expect(j, "/layers/2/activation");
  j = doc;
  j["layers"][0]["bias"][4] = "x";
  expect(j, "/layers/0/bias/4");
  j = doc;
  j["layers"][1]["in"] = 20;
  expect(j, "/layers/1/in");
  j = doc;
  j.erase("layers");
  expect(j, "missing field \"layers\"");
  // Size limits: layers of `width` relu units, all weights zero (a valid network otherwise).
  auto network = [&](int hidden_layers, int width) {
    nlohmann::json n = doc;
    n["layers"] = nlohmann::json::array();
    int in = 6;
    for (int l = 0; l <= hidden_layers; ++l) {
      const bool last = l == hidden_layers;
      const int out = last ? 3 : width;
      n["layers"].push_back({{"in", in}, {"out", out}, {"activation", last ? "exp_minus_one" : "relu"},
                             {"kernel_in_by_out", std::vector<std::vector<float>>(in, std::vector<float>(out, 0.0f))},
                             {"bias", std::vector<float>(out, 0.0f)}});
      in = out;
    }
    return n;
  };
  {
    const fs::path p = dir / "wide-ok.json";
    std::ofstream(p) << network(2, 200).dump();  // 6*200 + 200*200 + 200*3 = 41800 weights
    CHECK(brdf::NbrdfMaterial::load(p).eval({0.1, 0.2, 0.3})[0] == 0.0);
  }
  expect(network(2, 300), "/layers/1: the network reaches 91800 weights here, at most 65536");
  expect(network(16, 4), "/layers: 17 layers, at most 16");
  std::ofstream(dir / "bad.json") << "{ not json";
  CHECK_THROWS_AS(brdf::NbrdfMaterial::load(dir / "bad.json"), brdf::InputError);
  fs::remove_all(dir);
}
