// `platoon reproduce`: every figure and stated number of the paper, with a report. The
// reproduction itself (figures, checks, report) is the library's; this file parses the options,
// prints progress and draws the figures with gnuplot.

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <stdexcept>

#include "cli_support.h"
#include "commands.h"
#include "gnuplot.h"
#include "platoon/commands/reproduce.h"
#include "platoon/common/validation.h"
#include "platoon/reproduction/report.h"
#include "platoon/reproduction/reproduction.h"

namespace platoon::cli {
namespace {

using reproduction::CheckStatus;

int RunReproduce(const reproduction::ReproductionOptions& options) {
  const auto figures = reproduction::ReproductionFigures(options);
  InstallInterruptHandler();
  reproduction::ReproductionHooks hooks;
  hooks.draw = [](const std::filesystem::path& dir, const reproduction::Plot& plot) {
    RenderFigure(dir, plot.stem, plot.label, plot.gnuplot, plot.width, plot.height);
  };
  hooks.figure_started = [](const reproduction::FigureDefinition& f, int index, int count) {
    fmt::print(stderr, "reproduce: [{}/{}] {} ... ", index, count, f.name);
  };
  hooks.figure_finished = [](const reproduction::FigureRun& run) {
    // A figure found stale says why it was computed again (a first run has nothing to say).
    const bool recomputed =
        !run.reused && run.stale != "--force" && run.stale != reproduction::kNoEarlierRun;
    fmt::print(stderr, "{}{} ({:.1f} s)\n", run.reused ? "reused" : "done",
               recomputed ? ", computed again: " + run.stale : "", run.seconds);
  };
  hooks.stop = [] { return Interrupted(); };
  const auto interrupted = [] {
    std::cerr << "\nplatoon: interrupted; finished figures are kept, run again to continue\n";
    return kExitInterrupted;
  };
  reproduction::ReproductionResult result;
  try {
    result = reproduction::Reproduce(options, figures, hooks);
  } catch (const std::runtime_error&) {
    if (Interrupted()) return interrupted();  // e.g. gnuplot killed by the same signal
    throw;
  }
  if (result.interrupted) return interrupted();
  reproduction::WriteReport(options, figures, result);
  const reproduction::CheckSummary& s = result.summary;
  for (const reproduction::Check& c : result.checks) {
    if (c.status == CheckStatus::kFail) {
      fmt::print(stderr, "reproduce: check failed: {} (paper {}, computed {}, tolerance {})\n",
                 c.what, c.paper, FormatNumber(c.computed), c.tolerance);
    }
  }
  fmt::print("reproduce: wrote {}/report.md, report.html and the figures; {} of {} checks pass",
             options.out, s.passed, s.passed + s.failed);
  if (s.not_checked > 0)
    fmt::print(", {} not checked (they need the paper's sizes)", s.not_checked);
  fmt::print("\n");
  return s.failed > 0 ? kExitCheckFailed : kExitOk;
}

}  // namespace

Runner AddReproduceCommand(CLI::App& app) {
  auto options = std::make_shared<CommandOptions<reproduction::ReproductionOptions>>();
  const commands::CommandHelp& help = commands::ReproduceHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name),
      std::string(help.summary) +
          "\nExit status: 0 every check that ran passes, 2 rejected input (e.g. --out names a "
          "file or an unwritable directory), 4 a check failed, 130 interrupted.");
  options->Register(*cmd, commands::ReproduceOptions());
  return [options]() {
    reproduction::ReproductionOptions request;
    options->Apply(request);
    return RunReproduce(request);
  };
}

}  // namespace platoon::cli
