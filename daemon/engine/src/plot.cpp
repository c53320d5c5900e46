#include "gantryd/engine/plot.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "base/input_file.h"
#include "base/output_file.h"

extern char** environ;

namespace gantry::daemon {

namespace fs = std::filesystem;

bool run_gnuplot(const PlotFiles& files, const std::filesystem::path& png, std::string* why) {
  const fs::path dir = png.has_parent_path() ? png.parent_path() : fs::path(".");
  std::string tmpl = (dir / ".plot-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) {
    *why = "cannot create a temporary folder in " + dir.string();
    return false;
  }
  const fs::path tmp = tmpl;
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{tmp};
  try {
    for (const auto& [name, text] : files.data) brdf::write_output_file(tmp / name, text, "plot data");
    brdf::write_output_file(tmp / "plot.gp", "set terminal pngcairo size 900,600\nset output 'plot.png'\n" + files.script, "gnuplot script");
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  // gnuplot in the temporary folder, at most 30 s.
  pid_t pid = 0;
  const std::string script = (tmp / "plot.gp").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  const std::string cd_cmd = "cd '" + tmp.string() + "' && exec gnuplot plot.gp";
  const char* argv[] = {"/bin/sh", "-c", cd_cmd.c_str(), nullptr};
  const int rc = posix_spawn(&pid, "/bin/sh", &fa, nullptr, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    *why = "cannot start gnuplot";
    return false;
  }
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      *why = "gnuplot took longer than 30 s";
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !fs::exists(tmp / "plot.png")) {
    *why = WIFEXITED(status) && WEXITSTATUS(status) == 127 ? "gnuplot not found (Debian package gnuplot-nox)" : "gnuplot failed";
    return false;
  }
  try {
    brdf::write_output_file(png, brdf::read_file_unnoted(tmp / "plot.png", 64 << 20, "plot"), "plot");
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  return true;
}

int remove_plot_scratch(const fs::path& dir) {
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() == 12 && n.rfind(".plot-", 0) == 0 && fs::is_directory(e.symlink_status())) removed += fs::remove_all(e.path(), ec) > 0;
  }
  return removed;
}

namespace {
// A single-quoted gnuplot string: quotes doubled.
std::string quoted(const std::string& s) {
  std::string o = "'";
  for (const char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}
}  // namespace

bool labelled_pair(const std::filesystem::path& left, const std::string& left_label, const std::filesystem::path& right,
                   const std::string& right_label, int width_px, int height_px, const std::filesystem::path& png, std::string* why) {
  PlotFiles f;
  f.script = "set terminal pngcairo size " + std::to_string(width_px) + "," + std::to_string(height_px) +
             " font ',12' background rgb 'white'\nset output 'plot.png'\nset multiplot layout 1,2\n"
             "unset border\nunset tics\nunset key\nset size ratio -1\nset lmargin 0\nset rmargin 0\nset bmargin 0\nset tmargin 2\n";
  for (const auto& [file, label] : {std::pair{left, left_label}, std::pair{right, right_label}})
    f.script += "set title " + quoted(label) + " noenhanced\nplot " + quoted(std::filesystem::absolute(file).string()) +
                " binary filetype=png with rgbimage\n";
  f.script += "unset multiplot\n";
  return run_gnuplot(f, png, why);
}

}  // namespace gantry::daemon
