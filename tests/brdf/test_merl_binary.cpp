#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "base/error.h"
#include "brdf/material_source.h"
#include "brdf/merl_binary.h"
#include "scratch.h"
#include "shared_data.h"

namespace fs = std::filesystem;
namespace merl = brdf::merl;

namespace {

brdf::MerlTable pattern_table() {
  brdf::MerlTable t;
  for (std::size_t n = 0; n < t.raw.size(); ++n) t.raw[n] = std::sin(0.001 * static_cast<double>(n)) * 100.0 + 1e-7 * n;
  t.raw[12345] = -1.0;  // unmeasured
  return t;
}

std::vector<char> slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const fs::path& p, const std::vector<char>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

TEST_CASE("MERL .binary write then read is bit-exact", "[merl]") {
  const auto dir = test::scratch_folder("gantry-test", "merl");
  const auto t = pattern_table();
  brdf::write_merl_binary(dir / "a.binary", t);
  CHECK(fs::file_size(dir / "a.binary") == 12 + 3 * merl::kCells * 8);
  const auto r = brdf::read_merl_binary(dir / "a.binary");
  REQUIRE(r.raw.size() == t.raw.size());
  CHECK(std::memcmp(r.raw.data(), t.raw.data(), t.raw.size() * sizeof(double)) == 0);
  brdf::write_merl_binary(dir / "b.binary", r);
  CHECK(slurp(dir / "a.binary") == slurp(dir / "b.binary"));
  // Negative cells are kept, and reported as unmeasured.
  CHECK(!r.measured(0, 12345));
  CHECK(r.fr(1, 7) == Approx(t.raw[merl::kCells + 7] * 1.15 / 1500.0));
  fs::remove_all(dir);
}

TEST_CASE("Malformed MERL files give errors naming the file and the problem", "[merl]") {
  const auto dir = test::scratch_folder("gantry-test", "merl-bad");
  brdf::write_merl_binary(dir / "good.binary", pattern_table());
  const auto good = slurp(dir / "good.binary");
  auto expect_error = [&](const std::vector<char>& bytes, const std::string& name, const std::string& what) {
    spit(dir / name, bytes);
    try {
      brdf::read_merl_binary(dir / name);
      FAIL("no error for " << name);
    } catch (const brdf::InputError& e) {
      const std::string msg = e.what();
      CAPTURE(msg);
      CHECK(msg.find(name) != std::string::npos);
      CHECK(msg.find(what) != std::string::npos);
    }
  };
  expect_error(std::vector<char>(good.begin(), good.end() - 8), "truncated.binary", "truncated");
  auto big = good;
  big.resize(big.size() + 8, 0);
  expect_error(big, "oversized.binary", "oversized");
  auto dims = good;
  const std::int32_t wrong = 91;
  std::memcpy(dims.data() + 4, &wrong, 4);
  expect_error(dims, "dims.binary", "91");
  auto nan = good;
  const double q = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(nan.data() + 12 + 8 * (merl::kCells + 180), &q, 8);
  expect_error(nan, "nan.binary", "green channel at cell [0, 1, 0]");
  expect_error({}, "empty.binary", "truncated");
  CHECK_THROWS_AS(brdf::read_merl_binary(dir / "missing.binary"), brdf::InputError);
  fs::remove_all(dir);
}

TEST_CASE("A MERL file opens as a material with physical units", "[merl]") {
  const auto dir = test::scratch_folder("gantry-test", "merl-mat");
  brdf::MerlTable t;
  for (std::size_t l = 0; l < merl::kCells; ++l) {
    t.raw[l] = 1500.0;                      // red 1.0 /sr
    t.raw[merl::kCells + l] = 1500.0 / 1.15;  // green 1.0 /sr
    t.raw[2 * merl::kCells + l] = 3.0 * 1500.0 / 1.66;
  }
  brdf::write_merl_binary(dir / "flat.binary", t);
  const auto mats = brdf::open_materials({dir});
  REQUIRE(mats.size() == 1);
  CHECK(mats[0]->name() == "flat");
  const auto v = mats[0]->eval({0.3, 0.4, 0.5});
  CHECK(v[0] == Approx(1.0));
  CHECK(v[1] == Approx(1.0));
  CHECK(v[2] == Approx(3.0));
  CHECK_THROWS_AS(brdf::open_materials({dir / "nothing.binary"}), brdf::InputError);
  CHECK_THROWS_AS(brdf::open_materials({dir / "flat.binary", dir}), brdf::InputError);  // same name twice
  fs::remove_all(dir);
}
