#pragma once
// Figures through Debian's gnuplot: a script per figure, kept beside the images so that a
// reader can restyle and re-run it.

#include <filesystem>
#include <string>

#include "platoon/commands/frequency.h"

namespace platoon::cli {

// Writes `<dir>/<name>.gp` that draws `body` (plot commands, data paths relative to `dir`)
// twice, to <name>.png (pngcairo) and <name>.svg, and runs gnuplot in `dir`. `caption` goes
// under the plot. Throws std::runtime_error when gnuplot fails or is missing.
void RenderFigure(const std::filesystem::path& dir, const std::string& name,
                  const std::string& caption, const std::string& body, int width = 900,
                  int height = 600);

// The Bode plot of `frequency --plot`: magnitude [dB] (from ln |G|, so any magnitude can be
// drawn) over phase [deg], one curve per vehicle, to `path` (.png or .svg, PlotExtension); the
// data go inline in the script, and the image appears only when complete. Throws
// std::runtime_error when gnuplot fails or is missing.
void RenderBode(const std::string& path, const std::string& title,
                const commands::BodeTable& table);

}  // namespace platoon::cli
