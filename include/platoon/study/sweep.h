#pragma once
// Parameter sweeps: a grid of model parameters, metrics from the transient and stability
// analyses at every point, computed in parallel, appended crash-safely to a CSV, resumable.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/analysis/transient.h"

namespace platoon {

struct SweepAxis {
  std::string param;  // friction, rho_v, rho_x, gx, gv or n
  std::vector<double> values;
};

// `spec` is "start:stop:count" (count >= 1 evenly spaced values, both ends included) or a
// comma-separated list. Throws std::invalid_argument naming `field` (default
// "values (<param>)"), the value and the rule.
SweepAxis ParseSweepAxis(std::string_view param, std::string_view spec,
                         std::string_view field = {});

// Metric keys a sweep can compute, with their meaning (the `platoon transient` and
// `platoon stability` keys).
struct MetricInfo {
  std::string_view name;
  std::string_view help;
};
const std::vector<MetricInfo>& SweepMetrics();

struct SweepSpec {
  PlatoonParams base;           // the fixed parameters
  std::vector<SweepAxis> axes;  // the grid, last axis fastest
  std::vector<std::string> metrics = {"total_abs_error", "half_period", "stable"};
  int threads = 0;  // 0: all hardware threads
  TransientOptions transient;

  void Validate() const;
  std::int64_t size() const;
  PlatoonParams PointParams(std::int64_t index) const;
  std::vector<double> PointCoordinates(std::int64_t index) const;
};

// The metric values of one parameter set, as CSV cells (shortest round-trip numbers,
// "true"/"false", empty where undefined). Deterministic: the same parameters give the same
// text whatever thread computes them.
std::vector<std::string> EvaluateMetrics(const PlatoonParams& params,
                                         const std::vector<std::string>& metrics,
                                         const TransientOptions& transient);

struct SweepProgress {
  std::int64_t done = 0;  // finished points, reused ones included
  std::int64_t total = 0;
  double elapsed_seconds = 0.0;
  double eta_seconds = 0.0;  // from the points computed in this run
};

struct SweepOutcome {
  std::int64_t total = 0;
  std::int64_t computed = 0;  // in this run
  std::int64_t reused = 0;    // found in the CSV by --resume
  bool interrupted = false;
  double wall_seconds = 0.0;
};

// Runs the sweep into `csv_path`. Each finished point is appended as one line and flushed (so
// a kill loses no finished point); when all points are done the file is rewritten atomically in
// grid order, so the CSV is identical whatever the thread count. With `resume` the finished
// rows already in the file are kept (a torn last line is dropped) and only the others run;
// a file written for another sweep (different header or points) is an error.
// `stop` is polled between points; when it returns true no new point starts.
SweepOutcome RunSweep(const SweepSpec& spec, const std::string& csv_path, bool resume,
                      const std::function<void(const SweepProgress&)>& progress = {},
                      const std::function<bool()>& stop = {});

}  // namespace platoon
