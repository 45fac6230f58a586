#include "gnuplot.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"

extern char** environ;

namespace platoon::cli {
namespace {

// Runs gnuplot without a shell, so that no file name is ever interpreted: in `dir` (when not
// empty), the script read from `script` on stdin, stdout to `image` (or to `log` when empty)
// and stderr to `log`; the paths are relative to `dir`. Returns gnuplot's wait status, or -1
// with `error` set when it could not be started.
int RunGnuplot(const std::filesystem::path& dir, const std::string& script,
               const std::string& image, const std::string& log, std::string& error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!dir.empty()) posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, script.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0666);
  if (image.empty()) {
    posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, image.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0666);
  }
  char name[] = "gnuplot";
  char* argv[] = {name, nullptr};
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, name, &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    error = std::strerror(spawned);
    return -1;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      error = std::strerror(errno);
      return -1;
    }
  }
  return status;
}

bool Succeeded(int status) { return status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// A gnuplot single-quoted string holding `text` as data: a quote is doubled (gnuplot's escape
// in single quotes), and a control character, which would end the command, becomes a space.
std::string GnuplotQuoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      quoted += ' ';
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

}  // namespace

void RenderFigure(const std::filesystem::path& dir, const std::string& name,
                  const std::string& caption, const std::string& body, int width, int height) {
  const std::string script = name + ".gp";
  {
    std::ofstream gp(dir / script);
    // Enhanced text: the figures' labels write sub- and superscripts (z_0, T_{0,N}, 10^{%T})
    // and UTF-8 symbols (ρ, ω, ∞); the caption is plain text (file names have underscores).
    gp << "set encoding utf8\nset datafile separator ','\nset key inside left top opaque\n"
       << "set grid\nset bmargin 6\n";
    gp << fmt::format("set label 99 {} at screen 0.5, 0.03 center font ',10' noenhanced\n",
                      GnuplotQuoted(caption));
    for (const auto& [term, ext] : {std::pair{"pngcairo", "png"}, std::pair{"svg", "svg"}}) {
      gp << fmt::format("set terminal {} size {},{} enhanced{}\nset output '{}.{}.tmp'\n", term,
                        width, height, std::string(term) == "svg" ? " dynamic" : "", name, ext);
      gp << body << "\nunset output\n";
    }
  }
  // gnuplot runs in `dir`, so the directory's name appears in no command and no script.
  std::string error;
  const int status = RunGnuplot(dir, script, "", name + ".log", error);
  if (!Succeeded(status)) {
    throw std::runtime_error(fmt::format(
        "gnuplot failed on {} ({}; is gnuplot-nox installed?)", (dir / script).string(),
        status < 0 ? "cannot run gnuplot: " + error : "see " + (dir / name).string() + ".log"));
  }
  std::filesystem::remove(dir / (name + ".log"));
  // Images appear only when complete, like every other output.
  for (const char* ext : {".png", ".svg"}) {
    std::filesystem::rename(dir / (name + ext + ".tmp"), dir / (name + ext));
  }
}

void RenderBode(const std::string& path, const std::string& title,
                const commands::BodeTable& table) {
  const std::string terminal = commands::PlotExtension(path) == ".png"
                                   ? "pngcairo size 900,700 noenhanced"
                                   : "svg size 900,700 dynamic noenhanced";
  // Written through a symbolic link, like every output (OutputTarget).
  const std::string target = OutputTarget(path, "plot");
  const std::string temp_image = fmt::format("{}.tmp-{}", target, ::getpid());
  const std::string script_path = temp_image + ".gp";
  const std::size_t columns = table.vehicles.size();
  {
    std::ofstream gp(script_path);
    if (!gp) throw std::runtime_error("cannot write the gnuplot script " + script_path);
    gp << "$data << EOD\n";
    for (std::size_t j = 0; j < table.omega.size(); ++j) {
      gp << FormatNumber(table.omega[j]);
      for (std::size_t c = 0; c < columns; ++c) {
        const double db = 20.0 * table.log_mag[j * columns + c] / std::log(10.0);
        gp << ' ' << (std::isfinite(db) ? FormatNumber(db) : std::string("NaN")) << ' '
           << FormatNumber(table.phase[j * columns + c]);
      }
      gp << '\n';
    }
    gp << "EOD\n";
    // The image goes to gnuplot's stdout (RunGnuplot), so its name is not in the script.
    gp << fmt::format("set terminal {}\n", terminal);
    gp << "set datafile missing 'NaN'\nset logscale x\nset grid\nset key outside right\n";
    gp << "set multiplot layout 2,1 title " << GnuplotQuoted(title) << "\n";
    // The upper 160 dB: the magnitude falls by thousands of dB beyond the pole bound.
    double top = -1e300;
    for (const double l : table.log_mag) {
      if (std::isfinite(l)) top = std::max(top, 20.0 * l / std::log(10.0));
    }
    if (top > -1e300) {
      gp << fmt::format("set yrange [{}:{}]\n", std::floor(top / 10.0) * 10.0 - 160.0,
                        std::ceil(top / 10.0) * 10.0 + 10.0);
    }
    gp << "set ylabel 'magnitude [dB]'\nset format x ''\n";
    std::string mag = "plot ", phase = "plot ";
    for (std::size_t k = 0; k < columns; ++k) {
      const std::string sep = k == 0 ? "" : ", ";
      mag += fmt::format("{}$data using 1:{} with lines title 'vehicle {}'", sep, 2 + 2 * k,
                         table.vehicles[k]);
      phase += fmt::format("{}$data using 1:{} with lines title 'vehicle {}'", sep, 3 + 2 * k,
                           table.vehicles[k]);
    }
    gp << mag << '\n';
    gp << "set format x '%g'\nset xlabel 'omega [rad/s]'\nset ylabel 'phase [deg]'\n"
       << "set yrange [-180:180]\nset ytics 90\n";
    gp << phase << "\nunset multiplot\n";
  }
  const std::string log_path = temp_image + ".log";
  std::string error;
  const int status = RunGnuplot({}, script_path, temp_image, log_path, error);
  std::string log = status < 0 ? "cannot run gnuplot: " + error : std::string();
  {
    std::ifstream in(log_path);
    std::string text;
    if (std::getline(in, text, '\0')) log += text;
  }
  std::filesystem::remove(script_path);
  std::filesystem::remove(log_path);
  if (!Succeeded(status)) {
    std::filesystem::remove(temp_image);
    throw std::runtime_error(
        fmt::format("gnuplot failed on the Bode plot (is gnuplot-nox installed?): {}", log));
  }
  std::filesystem::rename(temp_image, target);
}

}  // namespace platoon::cli
