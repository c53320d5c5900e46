// The base library (core/base): what every layer relies on, checked against the contracts in its
// headers: errors that name file, pointer or field, value and bound; the input layer's refusals; the
// output layer's all-or-nothing writes; the checksums.
#include <sys/stat.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "base/checksum.h"
#include "base/closest_names.h"
#include "base/config_node.h"
#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "base/request_fields.h"
#include "base/rng.h"
#include "base/units.h"
#include "scratch.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("ConfigNode errors name the file, the JSON pointer, the value and the bound", "[base]") {
  const nlohmann::json j = nlohmann::json::parse(R"({"axes": [{"max_velocity": -3, "steps": 2.5, "pair": [1, null],
                                                     "a/b~c": 1, "name": 7}]})");
  const gantry::ConfigNode root(j, "f.json");
  const gantry::ConfigNode axis = root.child("axes").at(0);
  CHECK(axis.pointer() == "/axes/0");
  CHECK_THROWS_WITH(axis.range("max_velocity", 0.001, 1000), "f.json: /axes/0/max_velocity = -3: must lie within [0.001, 1000]");
  CHECK_THROWS_WITH(axis.integer("steps", 0, 10), "f.json: /axes/0/steps = 2.5: must be a whole number");
  CHECK_THROWS_WITH(axis.numbers("pair", 2), Contains("/axes/0/pair") && Contains("2 finite numbers"));
  CHECK_THROWS_WITH(axis.string("a/b~c"), "f.json: /axes/0/a~1b~0c = 1: must be a string");  // RFC 6901 escapes
  CHECK_THROWS_WITH(axis.string("name"), "f.json: /axes/0/name = 7: must be a string");
  CHECK_THROWS_WITH(axis.number("gone"), "f.json: /axes/0/gone: missing");
  CHECK_THROWS_WITH(axis.only_keys({"max_velocity", "steps"}), Contains("unknown key") && Contains("known here: max_velocity, steps"));
  CHECK_THROWS_AS(axis.number("gone"), brdf::InputError);  // ConfigError is an input error: exit code 2
  CHECK(axis.number("gone", 4.5) == 4.5);
}

TEST_CASE("Request fields are read as the API documents them: FIELD: VALUE and the bound", "[base]") {
  using nlohmann::json;
  CHECK_THROWS_WITH(brdf::field_integer(json(0), "samples", 1, 200), "samples: 0 outside [1, 200]");
  CHECK_THROWS_WITH(brdf::field_integer(json(2.5), "samples", 1, 200), "samples: 2.5 is not a whole number");
  CHECK_THROWS_WITH(brdf::field_integer(json("5"), "samples", 1, 200), "samples: \"5\" is not a number");
  CHECK_THROWS_WITH(brdf::field_integer(json(1e300), "samples", 1, 200), "samples: 1e+300 is not a whole number");
  CHECK(brdf::field_integer(json(20.0), "samples", 1, 200) == 20);
  CHECK(brdf::field_seed(json(18446744073709551615ull), "seed") == 18446744073709551615ull);
  CHECK_THROWS_WITH(brdf::field_seed(json(-1), "seed"), Contains("seed: -1 outside [0, "));
  CHECK_THROWS_WITH(brdf::field_flag(json(1), "render"), "render: 1 is not true or false");
  CHECK_THROWS_WITH(brdf::field_real(json(3.0), "qc/coverage", 0.5, 0.999), "qc/coverage: 3.0 outside [0.5, 0.999]");
  CHECK_THROWS_WITH(brdf::only_fields(json::parse(R"({"name": 1, "nmae": 2})"), "", {"name"}), "nmae: unknown field");
  CHECK_THROWS_WITH(brdf::only_fields(json(3), "", {"name"}), "(body): 3 is not a JSON object");
  CHECK_THROWS_WITH(brdf::only_fields(json::parse(R"({"x": 1})"), "qc", {"reference"}), "qc/x: unknown field");
  CHECK_THROWS_WITH(brdf::only_fields(json(3), "qc", {"reference"}), "qc: 3 is not a JSON object");
  try {
    brdf::field_text(json(4), "name");
    FAIL("a number taken for text");
  } catch (const brdf::FieldError& e) {
    CHECK(e.field() == "name");  // the API's 400 names it
  }
  // Characters, not bytes: 128 two-byte characters are 128.
  std::string accented;
  for (int i = 0; i < 128; ++i) accented += "\xc3\xa9";
  CHECK_NOTHROW(brdf::check_text("name", accented, 128, false));
  CHECK_THROWS_WITH(brdf::check_text("name", accented + "e", 128, false), "name: longer than 128 characters");
  CHECK_THROWS_WITH(brdf::check_text("name", "a\tb", 128, false), "name: contains a control character");
  CHECK_THROWS_WITH(brdf::check_text("name", "", 128, false), "name: must not be empty");
}

TEST_CASE("The input layer refuses what is not a bounded regular file, and bounds JSON", "[base]") {
  const fs::path dir = test::scratch_folder("gantry-base", "input");
  const fs::path fifo = dir / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(brdf::check_input_file(fifo, 100, "thing"), Contains("pipe") && Contains("thing"));  // never blocks
  CHECK_THROWS_AS(brdf::check_input_file(dir, 100, "thing"), brdf::InputError);
  CHECK_THROWS_AS(brdf::check_input_file(dir / "none", 100, "thing"), brdf::InputError);
  std::ofstream(dir / "big") << std::string(101, 'x');
  CHECK_THROWS_WITH(brdf::read_input_file(dir / "big", 100, "thing"), Contains("big") && Contains("100"));
  CHECK(brdf::read_input_file(dir / "big", 101, "thing").size() == 101);
  CHECK_THROWS_WITH(brdf::parse_json_input(std::string(70, '[') + std::string(70, ']'), "deep.json"),
                    Contains("deep.json") && Contains("nested deeper than 64"));
  CHECK_THROWS_WITH(brdf::parse_json_input("{\"a\": 1e400}", "huge.json"), Contains("huge.json"));
  CHECK(brdf::json_excerpt(std::string(200, 'y')).size() <= 70);
  fs::remove_all(dir);
}

TEST_CASE("The output layer replaces a file whole or not at all, and never an input", "[base]") {
  const fs::path dir = test::scratch_folder("gantry-base", "output");
  const fs::path out = dir / "out.txt";
  brdf::write_output_file(out, "first", "test output");
  CHECK(slurp(out) == "first");
  {
    brdf::OutputSet set;
    std::ofstream(set.add(out)) << "second";
    // destroyed without commit(): the target keeps its content, no temporary stays
  }
  CHECK(slurp(out) == "first");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    CHECK_FALSE(brdf::is_temporary_output(e.path().filename().string()));
  }
  CHECK(files == 1);
  CHECK(brdf::is_temporary_output(".out.txt.tmp.a1B2c3"));
  CHECK_FALSE(brdf::is_temporary_output("out.txt"));

  const fs::path in = dir / "in.txt";
  std::ofstream(in) << "measured";
  brdf::read_input_file(in, 100, "an input");
  CHECK_THROWS_AS(brdf::write_output_file(in, "overwritten", "test output"), brdf::InputError);
  CHECK(slurp(in) == "measured");
  fs::create_symlink(out, dir / "link.txt");
  CHECK_THROWS_AS(brdf::check_output_target(dir / "link.txt", "test output"), brdf::InputError);
  CHECK_THROWS_AS(brdf::check_output_target("/dev/null", "test output"), brdf::InputError);
  CHECK(brdf::path_within(dir / "a" / ".." / "out.txt", dir));
  CHECK_FALSE(brdf::path_within(dir / ".." / "elsewhere", dir));
  fs::remove_all(dir);
}

TEST_CASE("Checksums: XXH3's published value, streaming equals one shot, hex as 16 digits", "[base]") {
  CHECK(brdf::xxh3_64("", 0) == 0x2D06800538D394C2ull);  // XXH3_64bits of the empty input, seed 0 (xxHash)
  const std::string text = "the quick brown fox jumps over the lazy dog";
  brdf::Xxh3 x;
  x.update(text.data(), 10);
  x.update(text.data() + 10, text.size() - 10);
  CHECK(x.value() == brdf::xxh3_64(text.data(), text.size()));
  brdf::Checksum64 whole_words, cut;
  whole_words.update(text.data(), 16);
  whole_words.update(text.data() + 16, text.size() - 16);
  CHECK(whole_words.value() == brdf::checksum64(text.data(), text.size()));  // cut at a multiple of 8
  cut.update(text.data(), 7);
  cut.update(text.data() + 7, text.size() - 7);
  CHECK(cut.value() != whole_words.value());  // each section's tail is padded (checksum.h)
  CHECK(brdf::checksum64("a", 1) != brdf::checksum64("b", 1));
  CHECK(brdf::hex64(0xabcull) == "0000000000000abc");
}

TEST_CASE("A generator started k draws later continues the same sequence", "[base]") {
  brdf::Rng a(12345);
  for (int i = 0; i < 1000; ++i) a.next_u64();
  brdf::Rng b(12345, 1000);
  for (int i = 0; i < 100; ++i) CHECK(a.next_u64() == b.next_u64());
  brdf::Rng c(12345, 0), d(12345);
  CHECK(c.next_u64() == d.next_u64());
}

TEST_CASE("Unit conversions are each other's inverse, in radians and seconds", "[base]") {
  CHECK(brdf::deg_to_rad(180) == Approx(std::numbers::pi));
  CHECK(brdf::rad_to_deg(brdf::deg_to_rad(37.5)) == Approx(37.5));
  CHECK(brdf::us_to_s(2'500'000) == Approx(2.5));
  CHECK(brdf::s_to_us(brdf::us_to_s(123.0)) == Approx(123.0));
}

TEST_CASE("Mistyped names: the optimal-string-alignment distance and the nearest names", "[base]") {
  // Worked values of the definition (Damerau's edits, no substring edited twice).
  CHECK(brdf::edit_distance("", "") == 0);
  CHECK(brdf::edit_distance("abc", "") == 3);
  CHECK(brdf::edit_distance("kitten", "sitting") == 3);  // two substitutions, one insertion
  CHECK(brdf::edit_distance("ca", "ac") == 1);           // one swap of neighbours
  CHECK(brdf::edit_distance("ca", "abc") == 3);          // OSA, where unrestricted Damerau gives 2
  CHECK(brdf::edit_distance("Blue", "blue") == 0);
  CHECK(brdf::edit_distance("acrilyc", "acrylic") == 2);
  const std::vector<std::string> names = {"blue-acrylic", "green-acrylic", "blue-fabric", "white-acrylic", "alum-bronze"};
  CHECK(brdf::closest_names("blue-acrilyc", names) == std::vector<std::string>{"blue-acrylic"});
  CHECK(brdf::closest_names("acrylic", names) == std::vector<std::string>{"blue-acrylic", "green-acrylic", "white-acrylic"});
  CHECK(brdf::closest_names("qqqqqqqqqqqq", names).empty());
  CHECK(brdf::closest_names(std::string(300, 'a'), names).empty());
  CHECK(brdf::did_you_mean("blue-fabrik", names) == " (did you mean blue-fabric?)");
  CHECK(brdf::did_you_mean("acrylic", names) == " (did you mean blue-acrylic, green-acrylic or white-acrylic?)");
  CHECK(brdf::did_you_mean("zzz", names).empty());
}
