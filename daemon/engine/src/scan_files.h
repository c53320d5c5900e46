#pragma once
// The files of a scan folder that are not JSON documents of their own kind (scan_job.h lists them).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/material.h"
#include "gantry/hw/camera.h"
#include "gantryd/engine/scanner.h"

namespace gantry::daemon {

// SAMPLES.json: each sample's measured direction [deg], rgb and sigma.
nlohmann::json samples_file(const std::vector<ScanSample>& s);
// 16-bit binary PGM (netpbm), big-endian samples.
std::string pgm(const hw::Frame& f);
// The in-plane curve as a plot (gnuplot): light at 45 deg, the view swept through the plane of
// incidence, the reconstruction and, when known, the truth. False with `why` when it cannot be drawn.
bool inplane_plot(const brdf::Material& rec, const brdf::Material* truth, const std::filesystem::path& png, std::string* why);

}  // namespace gantry::daemon
