#pragma once
// PNG plots through gnuplot (Debian's gnuplot-nox, installed by scripts/packages): the data and the
// script go to a private temporary folder beside the target, gnuplot runs with a time limit, and the
// PNG is moved into place through the output layer. A missing or failing gnuplot is reported, never
// fatal: a plot is a convenience beside the numbers it shows.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace gantry::daemon {

struct PlotFiles {
  std::vector<std::pair<std::string, std::string>> data;  // file name in the temporary folder, contents
  std::string script;                                      // gnuplot commands; writes "plot.png"
};

// False, with the reason in *why, when the plot could not be made.
bool run_gnuplot(const PlotFiles& files, const std::filesystem::path& png, std::string* why);

// Two PNG files side by side, each under its label (the truth and the reconstruction of a scan), as
// one PNG of `width_px` x `height_px`; false, with *why, when gnuplot cannot make it.
bool labelled_pair(const std::filesystem::path& left, const std::string& left_label, const std::filesystem::path& right,
                   const std::string& right_label, int width_px, int height_px, const std::filesystem::path& png, std::string* why);

// Removes the temporary folders a killed run_gnuplot left in `dir` (".plot-XXXXXX"); the number removed.
int remove_plot_scratch(const std::filesystem::path& dir);

}  // namespace gantry::daemon
