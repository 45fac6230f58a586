#include "gnuplot.h"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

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

}  // namespace platoon::cli
