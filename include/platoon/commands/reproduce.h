#pragma once
// `reproduce`: every figure and stated number of the paper, with the report
// (platoon/reproduction).

#include <filesystem>

#include <nlohmann/json.hpp>

#include "platoon/commands/options.h"
#include "platoon/reproduction/reproduction.h"

namespace platoon::commands {

const CommandHelp& ReproduceHelp();
const OptionTable<reproduction::ReproductionOptions>& ReproduceOptions();

// Draws one plot into a directory (the CLI and the Python module run gnuplot).
using DrawPlot = std::function<void(const std::filesystem::path& dir, const reproduction::Plot&)>;

struct ReproduceRun {
  reproduction::ReproductionResult result;
  nlohmann::json report;  // report.json (ReportJson); null when interrupted
};

// Runs the reproduction into options.out and, unless stopped, writes the report. `stop` is
// polled between figures and sweep points (possibly from the sweeps' worker threads).
ReproduceRun RunReproduce(const reproduction::ReproductionOptions& options, const DrawPlot& draw,
                          const Stop& stop = {});

}  // namespace platoon::commands
