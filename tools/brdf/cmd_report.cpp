// brdf report: the whole accuracy report in one run (slow by design): every direction set and
// reconstruction for n = 1..N, the run time of the optimiser against the error it reaches, sphere mode,
// renderings of reconstruction beside reference, PNG plots (gnuplot) and accuracy.md.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <fstream>
#include <map>
#include <memory>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "base/output_file.h"
#include "brdf/material_source.h"
#include "brdf/named_sets.h"
#include "brdf/render.h"
#include "commands.h"
#include "test_materials.h"
#include "brdf/dirs_file.h"
#include "eval_runner.h"
#include "pipeline_args.h"

namespace brdf::cli {
namespace {

using Json = nlohmann::json;

struct ReportArgs {
  std::string model, out;
  std::vector<std::string> test;
  int max_n = 20, restarts = 50;
  std::uint64_t seed = 1;
};

struct Method {
  std::string label, set, reconstruction;
};

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

const std::vector<Method> kMethods = {
    {"optimised, best", "optimized", "best"}, {"optimised, paper", "optimized", "paper"},
    {"Table 1, best", "table1", "best"},      {"Table 1, paper", "table1", "paper"},
    {"random, best", "random", "best"},       {"random, paper", "random", "paper"},
    {"industry, best", "industry", "best"},   {"industry, paper", "industry", "paper"},
    {"Ward, optimised", "optimized", "ward"}, {"Ward, Table 1", "table1", "ward"}};

// One report run: the measurements in order (point sets, run time, sphere mode, renderings), then the
// files (plots, accuracy.md, report.json).
class Report {
 public:
  explicit Report(const ReportArgs& a)
      : a_(a), out_(a.out), model_(Model::open(a.model)), owned_(open_test_materials(a.test)), nt_(std::min(20, a.max_n)) {
    std::filesystem::create_directories(out_);
    for (const auto& m : owned_) mats_.push_back(m.get());
    tests_ = prepare_test_materials(model_, mats_);
    images_ = prepare_image_check(mats_, 128);
    for (const auto& t : tests_) proj_ += projection_rmse(model_, t).sum();
    proj_ /= 3.0 * tests_.size();
    report_ = {{"model", a.model}, {"model_checksum", model_.checksum_hex()}, {"seed", a.seed}, {"restarts", a.restarts},
               {"projection_bound", proj_}, {"results", Json::array()}};
    for (const auto& t : tests_) report_["test_materials"].push_back(t.name);
  }

  void point_sets() {
    for (const Method& m : kMethods) {
      DirectionRequest req;
      req.set = m.set;
      req.restarts = a_.restarts;
      req.seed = a_.seed;
      const bool ward = m.reconstruction == "ward";
      const auto ro = reconstruction_options(ward ? "best" : m.reconstruction, 0, 0);
      for (int n = 1; n <= a_.max_n; ++n) {
        if (const NamedSetInfo* set = named_set(m.set); set && !set_has(*set, n)) continue;
        spdlog::info("{}: n = {}", m.label, n);
        Json r = evaluate_point_set(model_, tests_, req, ro, ward, n, m.set, &images_);
        r["label"] = m.label;
        r["reconstruction"] = m.reconstruction;
        table_[m.label][n] = r["mean_mapped_rmse"].get<double>();
        if (r.contains("image")) {
          char b[48];
          std::snprintf(b, sizeof b, "%.2f / %d / %.3f", r["image"]["mean_levels"].get<double>(),
                        r["image"]["max_levels"].get<int>(), r["image"]["fraction_over_4"].get<double>());
          image_table_[m.label][n] = b;
        }
        report_["results"].push_back(r);
      }
    }
  }

  // Run time against error: the optimiser with more restarts, n = 20 (or max_n), best reconstruction.
  void run_time_vs_error() {
    for (int restarts : {1, 2, 5, 10, 25, 50}) {
      DirectionRequest req;
      req.set = set_name(NamedSet::optimized);
      req.restarts = restarts;
      req.seed = a_.seed;
      const auto t0 = std::chrono::steady_clock::now();
      const Json r = evaluate_point_set(model_, tests_, req, reconstruction_options("best", 0, 0), false, nt_, req.set);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      timing_.push_back({{"restarts", restarts}, {"seconds", secs}, {"mean_mapped_rmse", r["mean_mapped_rmse"]}});
    }
    report_["run_time_vs_error"] = {{"n", nt_}, {"points", timing_}};
  }

  // Sphere mode, with renderings of the reconstruction from the optimised slices.
  void sphere_mode() {
    const SphereData sphere = prepare_sphere_data(model_, tests_);
    for (const NamedSet named : {NamedSet::table2, NamedSet::optimized})
      for (Json& r : evaluate_sphere_sets(model_, sphere, set_name(named), "replay", Pipeline::paper, {1, 2, 5}, tests_, &images_)) {
        if (named == NamedSet::optimized) render_slices(sphere, r);
        report_["sphere"].push_back(r);
      }
  }

  // Renderings: the optimised directions found above, best reconstruction, beside the reference.
  void render_point_sets() {
    for (int n : {5, 10, 20}) {
      if (n > a_.max_n) continue;
      std::vector<RowBlend> rows;
      for (const Json& r : report_["results"])
        if (r["label"] == "optimised, best" && r["n"] == n)
          for (const Json& d : r["directions"])
            rows.push_back(*cell_row(model_, {d["cell"][0].get<int>(), d["cell"][1].get<int>(), d["cell"][2].get<int>()}));
      const RidgeSettings s = choose_settings(model_, rows, reconstruction_options("best", 0, 0));
      for (std::size_t t = 0; t < tests_.size(); ++t) {
        const Reconstruction r = reconstruct_rows(model_, rows, material_targets(model_, tests_[t], rows), nullptr, s, false);
        write_rendering(ReconstructedMaterial(tests_[t].name + "-n" + std::to_string(n), r), t,
                        "render-" + tests_[t].name + "-n" + std::to_string(n) + ".png");
      }
    }
  }

  void write_plots() const {
    std::ostringstream dat, tdat, gp;
    for (const auto& [label, byn] : table_) {
      dat << "\"" << label << "\"\n";
      for (const auto& [n, e] : byn) dat << n << " " << e << "\n";
      dat << "\n\n";
    }
    for (const auto& p : timing_) tdat << p["seconds"].get<double>() << " " << p["mean_mapped_rmse"].get<double>() << " "
                                       << p["restarts"].get<int>() << "\n";
    gp << "set terminal pngcairo size 900,600\nset grid\nset key outside right\n"
       << "set output 'error_vs_n.png'\nset xlabel 'samples n'\nset ylabel 'mapped RMSE (mean over materials x channels)'\n"
       << "set logscale y\nplot for [i=0:" << table_.size() - 1
       << "] 'error_vs_n.dat' index i using 1:2 with linespoints title columnheader(1)\n"
       << "unset logscale y\nset output 'error_vs_time.png'\nset xlabel 'optimiser run time [s] (n = " << nt_
       << ", 1 to 50 restarts)'\nset ylabel 'mapped RMSE'\n"
       << "plot 'error_vs_time.dat' using 1:2 with linespoints title 'optimised, best', '' using 1:2:3 with labels offset 0,1 notitle\n";
    write_output_file(out_ / "error_vs_n.dat", dat.str(), "plot data");
    write_output_file(out_ / "error_vs_time.dat", tdat.str(), "plot data");
    write_output_file(out_ / "plots.gp", gp.str(), "gnuplot script");
    const std::string cmd = "cd '" + out_.string() + "' && gnuplot plots.gp";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("gnuplot failed on " + (out_ / "plots.gp").string());
  }

  void write_markdown() const {
    std::ostringstream md;
    md << "# Accuracy report\n\nModel `" << a_.model << "` (checksum " << model_.checksum_hex() << "), " << tests_.size()
       << " test materials, seed " << a_.seed << ", " << a_.restarts << " restarts. Mapped RMSE over every model cell, mean over "
       << "materials x channels. Projection onto all components: " << proj_ << ".\n\n";
    error_table(md);
    md << "\n![error against n](error_vs_n.png)\n\n## Rendered-image error\n\nThe spheres of the paper's Fig. 2 (two "
       << "lights, 8-bit sRGB, 128 px), reconstruction against reference over the disc: mean pixel difference / largest / "
       << "fraction of pixels off by more than 4 levels (a pixel's difference is its largest channel difference; random "
       << "sets: first 5 draws).\n\n";
    image_error_table(md);
    md << "\n## Optimiser run time against error (n = " << nt_ << ")\n\n| restarts | seconds | RMSE |\n|---|---|---|\n";
    for (const auto& p : timing_)
      md << "| " << p["restarts"] << " | " << p["seconds"].get<double>() << " | " << p["mean_mapped_rmse"].get<double>() << " |\n";
    md << "\n![error against run time](error_vs_time.png)\n\n## Sphere mode\n\n| set | n | RMSE | image mean / max |\n|---|---|---|---|\n";
    for (const auto& r : report_["sphere"])
      md << "| " << r["method"].get<std::string>() << " | " << r["n"] << " | " << r["mean_mapped_rmse"] << " | "
         << r["image"]["mean_levels"].get<double>() << " / " << r["image"]["max_levels"].get<int>() << " |\n";
    md << "\n## Renderings\n\nOptimised directions, best reconstruction (left) beside the reference (right): "
       << "`render-MATERIAL-nN.png` (point mode, n = 5, 10, 20) and `render-sphere-MATERIAL-nN.png` (sphere mode, "
       << "optimised slices, n = 1, 2, 5).\n";
    write_output_file(out_ / "accuracy.md", md.str(), "accuracy report");
    write_json(out_ / "report.json", report_);
  }

 private:
  void render_slices(const SphereData& sphere, const Json& r) const {
    std::vector<int> slices;
    for (const auto& d : r["directions"]) slices.push_back(d["theta_d_deg"].get<int>());
    const RidgeSettings s = choose_slice_settings(model_, Pipeline::paper);
    for (std::size_t t = 0; t < tests_.size(); ++t) {
      const Reconstruction rec = reconstruction_from_coefficients(
          model_, s, slice_coefficients(model_, sphere.grams, sphere.projections[t], slices, s));
      write_rendering(ReconstructedMaterial(tests_[t].name, rec), t,
                      "render-sphere-" + tests_[t].name + "-n" + std::to_string(slices.size()) + ".png");
    }
  }

  // The reconstruction (left) beside test material t (right).
  void write_rendering(const Material& rec, std::size_t t, const std::string& file) const {
    const RenderOptions ro{192, 2.0};
    write_png(out_ / file, side_by_side({render_sphere(rec, ro), render_sphere(*mats_[t], ro)}));
  }

  void error_table(std::ostringstream& md) const {
    md << "| n |";
    for (const Method& m : kMethods) md << " " << m.label << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < kMethods.size(); ++i) md << "---|";
    md << "\n";
    for (int n = 1; n <= a_.max_n; ++n) {
      md << "| " << n << " |";
      for (const Method& m : kMethods) {
        const auto it = table_.find(m.label);
        if (it != table_.end() && it->second.count(n)) {
          char b[32];
          std::snprintf(b, sizeof b, " %.4f", it->second.at(n));
          md << b;
        }
        md << " |";
      }
      md << "\n";
    }
  }

  void image_error_table(std::ostringstream& md) const {
    md << "| n |";
    for (const auto& [label, byn] : image_table_) md << " " << label << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < image_table_.size(); ++i) md << "---|";
    md << "\n";
    for (int n = 1; n <= a_.max_n; ++n) {
      bool any = false;
      for (const auto& [label, byn] : image_table_) any |= byn.count(n) > 0;
      if (!any) continue;
      md << "| " << n << " |";
      for (const auto& [label, byn] : image_table_) md << " " << (byn.count(n) ? byn.at(n) : "") << " |";
      md << "\n";
    }
  }

  const ReportArgs& a_;
  const std::filesystem::path out_;
  const Model model_;
  const std::vector<std::unique_ptr<Material>> owned_;
  const int nt_;
  std::vector<const Material*> mats_;
  std::vector<TestMaterial> tests_;
  ImageCheck images_;
  double proj_ = 0;
  Json report_;
  std::map<std::string, std::map<int, double>> table_;
  std::map<std::string, std::map<int, std::string>> image_table_;
  Json timing_ = Json::array();
};

int run_report(const ReportArgs& a) {
  if (!have_gnuplot()) throw std::runtime_error("gnuplot not found (Debian package gnuplot-nox; scripts/setup installs it)");
  Report r(a);
  r.point_sets();
  r.run_time_vs_error();
  r.sphere_mode();
  r.render_point_sets();
  r.write_plots();
  r.write_markdown();
  std::printf("report written to %s (accuracy.md, report.json, error_vs_n.png, error_vs_time.png, renderings)\n", a.out.c_str());
  return 0;
}

}  // namespace

Action add_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  app.add_option("--model", a->model, "The model file")->required();
  app.add_option("--test", a->test, "Test materials: MERL .binary, NBRDF .json, folders, or sample:NAME")->required();
  app.add_option("--out", a->out, "Folder for the report")->required();
  app.add_option("--max-n", a->max_n, "Largest sample count")->capture_default_str()->check(CLI::Range(1, 50));
  app.add_option("--restarts", a->restarts, "Optimiser restarts")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--seed", a->seed, "Seed")->capture_default_str();
  return [a] { return run_report(*a); };
}

}  // namespace brdf::cli
