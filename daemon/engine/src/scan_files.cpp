#include "scan_files.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "base/units.h"
#include "brdf/rusinkiewicz.h"
#include "gantryd/engine/plot.h"

namespace gantry::daemon {

nlohmann::json samples_file(const std::vector<ScanSample>& s) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& x : s)
    a.push_back({{"theta_h_deg", x.measured.theta_h_rad * brdf::kDegPerRad},
                 {"theta_d_deg", x.measured.theta_d_rad * brdf::kDegPerRad},
                 {"phi_d_deg", x.measured.phi_d_rad * brdf::kDegPerRad},
                 {"rgb", x.value.f},
                 {"sigma", x.value.sigma}});
  return {{"samples", a}};
}

std::string pgm(const hw::Frame& f) {
  const int maxval = 65535;
  std::string out = "P5\n" + std::to_string(f.region.width) + " " + std::to_string(f.region.height) + "\n" +
                    std::to_string(maxval) + "\n";
  out.reserve(out.size() + f.pixels.size() * 2);
  for (const std::uint16_t p : f.pixels) {
    out.push_back(static_cast<char>(p >> 8));
    out.push_back(static_cast<char>(p & 0xff));
  }
  return out;
}

// The in-plane curve: light at 45 deg, the view swept through the plane of incidence (positive
// angles on the specular side), f_r per channel of the reconstruction and, when known, the truth.
bool inplane_plot(const brdf::Material& rec, const brdf::Material* truth, const std::filesystem::path& png, std::string* why) {
  const double li = brdf::deg_to_rad(45.0);
  const Eigen::Vector3d light(std::sin(li), 0, std::cos(li));
  std::string dat = "# theta_o_deg rec_r rec_g rec_b truth_r truth_g truth_b\n";
  for (int t = -85; t <= 85; ++t) {
    const double o = brdf::deg_to_rad(std::abs(t));
    const double side = t >= 0 ? -1.0 : 1.0;  // specular side: opposite the light
    const Eigen::Vector3d view(side * std::sin(o), 0, std::cos(o));
    if (t == 0 || (light - view).norm() < 1e-9) continue;
    const brdf::HalfDiff hd = brdf::from_light_view(light, view).hd;
    const brdf::Rgb a = rec.eval(hd);
    const brdf::Rgb b = truth ? truth->eval(hd) : a;
    char line[200];
    std::snprintf(line, sizeof line, "%d %.6g %.6g %.6g %.6g %.6g %.6g\n", t, std::max(a[0], 1e-6), std::max(a[1], 1e-6),
                  std::max(a[2], 1e-6), std::max(b[0], 1e-6), std::max(b[1], 1e-6), std::max(b[2], 1e-6));
    dat += line;
  }
  PlotFiles f;
  f.data.push_back({"inplane.dat", dat});
  f.script = "set title 'In-plane BRDF, light at 45 deg'\nset xlabel 'view angle [deg] (positive: specular side)'\n"
             "set ylabel 'f_r [1/sr]'\nset logscale y\nset format y '%g'\nset grid\nset key top left\n"
             "plot 'inplane.dat' using 1:2 with lines lw 2 lc rgb 'red' title 'reconstruction R', "
             "'' using 1:3 with lines lw 2 lc rgb 'dark-green' title 'G', '' using 1:4 with lines lw 2 lc rgb 'blue' title 'B'";
  if (truth)
    f.script += ", '' using 1:5 with lines dt 2 lc rgb 'red' title 'truth R', '' using 1:6 with lines dt 2 lc rgb 'dark-green' title 'G', "
                "'' using 1:7 with lines dt 2 lc rgb 'blue' title 'B'";
  f.script += "\n";
  return run_gnuplot(f, png, why);
}

}  // namespace gantry::daemon
