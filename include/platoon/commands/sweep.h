#pragma once
// `sweep`: parameter grids with transient and stability metrics at every point, into the
// crash-safe CSV journal or into memory, with the --json summary.

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "platoon/commands/options.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/study/sweep.h"

namespace platoon::commands {

struct SweepRequest {
  std::vector<std::string> params;  // one per axis
  std::vector<std::string> values;  // one per axis: start:stop:count or a list
  std::string metrics = "total_abs_error,half_period,stable";
  int threads = 0;
  std::string out;  // the CSV; empty: the table is kept in memory only
  bool resume = false;
  TransientOptions transient;  // error_rtol
  SimulationSpec spec;         // the fixed model fields and the integrator
};

const CommandHelp& SweepHelp();
const OptionTable<SweepRequest>& SweepOptions();

// The request as a sweep: every --param paired with its --values, validated
// (SweepSpec::Validate); with `require_out` an empty `out` is rejected (the command line's
// sweep writes its CSV).
SweepSpec MakeSweepSpec(const SweepRequest& request, bool require_out = false);

// One column of the table, in grid order.
struct SweepColumnData {
  enum Kind { kNumber, kFlag, kText };
  std::string name;
  Kind kind = kNumber;
  bool integer = false;            // an axis of integers (n)
  std::vector<double> numbers;     // kNumber: NaN where the cell is empty
  std::vector<std::string> texts;  // kFlag ("true", "false", "") and kText
};

struct SweepRun {
  SweepSpec spec;
  SweepOutcome outcome;
  std::vector<SweepColumnData> columns;  // the axes, then the metrics
};

// How RunSweepRequest runs: what the command line and the Python module ask differently.
struct SweepRunOptions {
  bool require_out = false;  // an empty request.out is an error (the command line's sweep)
  bool keep_columns = true;  // the table in memory (SweepRun::columns); false: the file only
  std::function<void(const SweepProgress&)> progress;  // after each finished point; may be empty
};

// The one pipeline of `sweep` (the command line and the Python module): the request as a
// sweep (MakeSweepSpec), run on spec.threads threads into request.out (resumable, as
// `platoon sweep`) and, with options.keep_columns, into memory; the table comes back by column
// (a point not computed, because it failed or the run was stopped, or reused by an incomplete
// resume, has empty cells). `stop` is polled before every point.
SweepRun RunSweepRequest(const SweepRequest& request, const SweepRunOptions& options,
                         const Stop& stop = {});
// RunSweepRequest(request, {}, stop).
SweepRun RunSweepRequest(const SweepRequest& request, const Stop& stop = {});

// The distribution of every numeric metric over the points that have it (Summarize:
// {metric: {count, min, median, p95, max}}, the 95th percentile and the median by linear
// interpolation between order statistics): of `columns` when given, else of request.out when
// the sweep is complete; null when neither is there.
nlohmann::json SweepStatistics(const SweepRequest& request, const SweepOutcome& outcome,
                               const std::vector<SweepColumnData>* columns = nullptr);

// The --json summary: total, computed, reused, interrupted, wall_seconds, out, threads,
// workers, ranks (MPI processes; 1 without MPI), seconds_per_point (wall_seconds per point
// computed in this run, null when none was), not_applicable, failed [{index, point, error}],
// statistics (SweepStatistics), parameters (the fixed model as given, with the table file,
// spread and seed: ModelJson; each point then resolves its vehicles, SweepPlan).
nlohmann::json SweepJson(const SweepRequest& request, const SweepOutcome& outcome,
                         const std::vector<SweepColumnData>* columns = nullptr);

// What the command line says about a finished sweep on stderr, one line each (no newline): the
// metrics left empty, the failed points, the summary (unless `json`: the JSON is printed
// instead) and, after an interruption or failures, how to finish the sweep.
std::vector<std::string> SweepMessages(const SweepRequest& request, const SweepOutcome& outcome,
                                       bool json);

}  // namespace platoon::commands
