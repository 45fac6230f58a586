#pragma once
// Running the reproduction: each figure is computed (or reused when its parameters are
// unchanged), drawn through a caller-supplied function, and checked against the numbers the
// paper states. Nothing here prints; progress goes to the hooks, results come back as data.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "platoon/reproduction/check.h"
#include "platoon/reproduction/figures.h"

namespace platoon::reproduction {

struct ReproductionOptions {
  std::string out = "reproduce";  // output directory
  bool quick = false;             // small sizes (QuickSizes) instead of the paper's
  bool force = false;             // recompute figures whose parameters are unchanged
  int threads = 0;                // sweep workers (0: all hardware threads)

  // Throws std::invalid_argument("<field> = <value> is invalid: <rule>") for a negative thread
  // count, an empty `out`, or an `out` that names something other than a directory.
  void Validate() const;
};

// Creates `out` (and its parents) and makes sure a file can be written in it, before anything
// is computed. Throws std::invalid_argument naming `out` when it cannot.
void PrepareOutputDirectory(const std::string& out);

// FigureRun::stale of a figure that has no manifest (never finished in this directory).
inline constexpr const char* kNoEarlierRun = "no record of an earlier run";

struct FigureRun {
  std::string name;
  double seconds = 0.0;
  bool reused = false;  // parameters unchanged and every output as written: not recomputed
  // Why it was computed: "--force", "no record of an earlier run", "its parameters changed",
  // "<file> is missing", "<file> changed since it was written", ...; empty when reused.
  std::string stale;
  FigureTables tables;  // what the figure handed to its checks
};

struct ReproductionHooks {
  // Draws one plot into `dir`: must leave <stem>.png and <stem>.svg there (the CLI runs
  // gnuplot on Plot::gnuplot). Required.
  std::function<void(const std::filesystem::path& dir, const Plot& plot)> draw;
  std::function<void(const FigureDefinition& figure, int index, int count)> figure_started;
  std::function<void(const FigureRun& run)> figure_finished;
  std::function<bool()> stop;  // polled between figures and sweep points
};

struct ReproductionResult {
  bool interrupted = false;        // stopped through hooks.stop; finished figures are kept
  std::vector<FigureRun> figures;  // in the order run
  std::vector<Check> checks;       // empty when interrupted
  CheckSummary summary;
  double total_seconds = 0.0;
};

// Runs `figures` into options.out (PrepareOutputDirectory first). A finished figure leaves
// <name>.params.json (its parameters, for the reader) and <name>.manifest.json: the parameters
// and the size and 64-bit FNV-1a checksum (study/result_sink.h RowChecksum) of every output
// (FigureDefinition::Outputs). A figure is reused (unless options.force) only when its manifest
// records FigureDefinition::params and every output still has the recorded size and checksum;
// its check tables are then read back from its CSV files. Otherwise (a file missing, cut short,
// emptied or edited) it is computed again, its sweeps resuming from the rows their own
// checksums vouch for. The manifest is removed before and written only after the figure is
// computed and drawn, so an interrupted figure reruns.
ReproductionResult Reproduce(const ReproductionOptions& options,
                             const std::vector<FigureDefinition>& figures,
                             const ReproductionHooks& hooks);

// The paper's figures at the sizes `options` asks for.
std::vector<FigureDefinition> PaperFigures(const ReproductionOptions& options);
// What `reproduce` runs: the paper's figures, then the extensions (ExtensionFigures).
std::vector<FigureDefinition> ReproductionFigures(const ReproductionOptions& options);

}  // namespace platoon::reproduction
