#pragma once
// Parameter sweeps: a grid of model parameters (SweepPlan), metrics from the transient and
// stability analyses at every point (the metric table), computed by an evaluator (serial,
// thread pool) into a result sink (the crash-safe, resumable CSV journal; memory).

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "platoon/analysis/transient.h"
#include "platoon/model/platoon_params.h"
#include "platoon/study/evaluator.h"
#include "platoon/study/metric_table.h"
#include "platoon/study/result_sink.h"
#include "platoon/study/sweep_plan.h"

namespace platoon {

struct SweepSpec {
  PlatoonParams base;           // the fixed parameters
  VehicleVariation variation;   // per-vehicle table, spread and seed (SweepPlan)
  std::vector<SweepAxis> axes;  // the grid, last axis fastest
  std::vector<std::string> metrics = {"total_abs_error", "half_period", "stable"};
  int threads = 0;  // 0: all hardware threads (at most ThreadPoolEvaluator::kMaxThreads)
  TransientOptions transient;

  // Checks everything that can be checked before a point is computed, and throws
  // std::invalid_argument naming the field: the base and transient options, the axes and the
  // grid size (SweepPlan), the metric names (SelectMetrics), `threads`, the parameters of
  // every point, and that no metric needing the transient run is asked where the transient
  // applies to no point (the leader step is the experiment; a ring has none, so such a sweep
  // would be nothing but empty cells). Other metrics that do not apply are not errors: their
  // cells are left empty and RunSweep reports why.
  void Validate() const;
  SweepPlan plan() const { return SweepPlan(base, axes, variation); }
  std::int64_t size() const;  // the grid size (GridSize)
  PlatoonParams PointParams(std::int64_t index) const;
  std::vector<double> PointCoordinates(std::int64_t index) const;
};

// Everything of `spec` besides the grid's coordinates, the metrics and the thread count that
// decides a row's values, as canonical JSON text (SweepLayout::stamp): the base model with its
// per-vehicle arrays, the variation (table rows, spread, seed), the transient options, the
// solver options and the disturbances.
std::string SweepStamp(const SweepSpec& spec);

// The metric values of one parameter set as CSV cells (FormatCell of EvaluatePoint): shortest
// round-trip numbers, "true"/"false", empty where undefined or not applicable. Throws
// std::invalid_argument for an unknown metric name.
std::vector<std::string> EvaluateMetrics(const PlatoonParams& params,
                                         const std::vector<std::string>& metrics,
                                         const TransientOptions& transient);

struct SweepProgress {
  std::int64_t done = 0;    // finished points, reused ones included
  std::int64_t reused = 0;  // of `done`, found in the sink
  std::int64_t total = 0;
  double elapsed_seconds = 0.0;
  double eta_seconds = 0.0;  // from the points computed in this run
};

// A point whose evaluation threw: it has no row, and a later resume computes it again.
struct PointFailure {
  std::int64_t index = 0;
  std::string point;  // "friction = 1.6, n = 100"
  std::string message;
};

struct SweepOutcome {
  std::int64_t total = 0;
  std::int64_t computed = 0;  // in this run
  std::int64_t reused = 0;    // found in the sink (a resumed CSV)
  bool interrupted = false;   // `stop` ended the run before every point was done
  double wall_seconds = 0.0;
  int workers = 0;  // points computed at once
  int ranks = 1;    // processes that computed them (SweepEvaluator::ranks)
  // Metrics that do not apply at some point (their cells are empty there) -> why, e.g.
  // "stable" -> "order = 2: it is for the third-order vehicle (order 3)". Points ruled out by
  // the same field and rule share one entry, with their values listed.
  std::map<std::string, std::string> not_applicable;
  std::vector<PointFailure> failed;  // in grid order
  bool complete() const { return computed + reused == total; }
};

// Runs the sweep: validates it (SweepSpec::Validate) before the sink is opened, asks the sink
// which points it already holds, has `evaluator` compute the others and hands every finished
// row to the sink, then closes the sink (complete when every point has its row). A point
// whose evaluation throws is recorded in SweepOutcome::failed and the sweep goes on; a
// diverged simulation is a result, not a failure (status "diverged", no E).
// `progress` is called after each finished point, never concurrently; `stop` is polled
// before each point starts (possibly from several threads) and when it returns true no new
// point starts.
SweepOutcome RunSweep(const SweepSpec& spec, SweepEvaluator& evaluator, ResultSink& sink,
                      const std::function<void(const SweepProgress&)>& progress = {},
                      const std::function<bool()>& stop = {});

// The sweep into a CSV file with `spec.threads` threads: RunSweep with a ThreadPoolEvaluator
// and a CsvJournalSink(csv_path, resume). Each finished point is appended as one line and
// flushed (so a kill loses no finished point); when all points are done the file is rewritten
// atomically in grid order, so the CSV is identical whatever the thread count. With `resume`
// the finished rows already in the file are kept (a torn last line is dropped) and only the
// others run; a file written for another sweep (different header or points) is an error.
SweepOutcome RunSweep(const SweepSpec& spec, const std::string& csv_path, bool resume,
                      const std::function<void(const SweepProgress&)>& progress = {},
                      const std::function<bool()>& stop = {});

}  // namespace platoon
