#include "gnuplot.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "platoon/common/validation.h"

namespace platoon::cli {

void RenderFigure(const std::filesystem::path& dir, const std::string& name,
                  const std::string& caption, const std::string& body, int width, int height) {
  const std::string script = name + ".gp";
  {
    std::ofstream gp(dir / script);
    gp << "set datafile separator ','\nset key inside left top opaque\nset grid\n"
       << "set bmargin 6\n";
    gp << fmt::format("set label 99 \"{}\" at screen 0.5, 0.03 center font ',10'\n", caption);
    for (const auto& [term, ext] : {std::pair{"pngcairo", "png"}, std::pair{"svg", "svg"}}) {
      gp << fmt::format("set terminal {} size {},{} {}\nset output '{}.{}.tmp'\n", term, width,
                        height, std::string(term) == "svg" ? "dynamic" : "noenhanced", name, ext);
      gp << body << "\nunset output\n";
    }
  }
  const std::string cmd =
      fmt::format("cd '{}' && gnuplot '{}' > '{}.log' 2>&1", dir.string(), script, name);
  if (std::system(cmd.c_str()) != 0) {
    throw std::runtime_error(
        fmt::format("gnuplot failed on {} (see {}.log; is gnuplot-nox installed?)",
                    (dir / script).string(), (dir / name).string()));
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
  const std::string temp_image = fmt::format("{}.tmp-{}", path, ::getpid());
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
    gp << fmt::format("set terminal {}\nset output '{}'\n", terminal, temp_image);
    gp << "set datafile missing 'NaN'\nset logscale x\nset grid\nset key outside right\n";
    gp << "set multiplot layout 2,1 title '" << title << "'\n";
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
    gp << phase << "\nunset multiplot\nunset output\n";
  }
  const std::string log_path = temp_image + ".log";
  const std::string command = fmt::format("gnuplot '{}' > '{}' 2>&1", script_path, log_path);
  const int status = std::system(command.c_str());
  std::string log;
  {
    std::ifstream in(log_path);
    std::getline(in, log, '\0');
  }
  std::filesystem::remove(script_path);
  std::filesystem::remove(log_path);
  if (status != 0) {
    std::filesystem::remove(temp_image);
    throw std::runtime_error(
        fmt::format("gnuplot failed on the Bode plot (is gnuplot-nox installed?): {}", log));
  }
  std::filesystem::rename(temp_image, path);
}

}  // namespace platoon::cli
