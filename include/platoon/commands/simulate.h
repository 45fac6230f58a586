#pragma once
// `simulate`: one scenario integrated with error control, its trajectories sampled on a time
// grid (to a CSV file, or into memory), and the --json summary.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "platoon/commands/options.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"

namespace platoon::commands {

struct SimulateRequest {
  // TOML scenario file (LoadSpecFile, io/scenario_file.h); read when the option is set, so that
  // the options set after it override the file.
  std::string scenario_file;
  SimulationSpec spec;
};

const CommandHelp& SimulateHelp();
// scenario_file (positional), then every field of SimulationFields().
const OptionTable<SimulateRequest>& SimulateOptions();

// The --json summary: the result (status, t_final, max_abs_spacing_error, solver), "command",
// "parameters" (the spec as used: ToJson(SimulationSpec) with the model of ModelJson, large
// per-vehicle arrays in "<out>.vehicles.csv") and "samples" (rows written).
nlohmann::json SimulateJson(const SimulationSpec& spec, const SimulationResult& result,
                            std::int64_t samples);

// Trajectories sampled at SampleTimes(t_end, dt) and kept in memory.
struct SampledTrajectories {
  std::vector<double> t;               // the sample times reached
  std::vector<std::int64_t> vehicles;  // the chosen vehicles (SelectedVehicles), the columns
  std::vector<Quantity> quantities;
  // One table per quantity, in `quantities` order: t.size() rows by vehicles.size() columns,
  // row-major. The same doubles the CSV writer prints.
  std::vector<std::vector<double>> values;
};

struct SampledRun {
  SimulationResult result;
  SampledTrajectories samples;  // empty unless SimulateSinks::keep_samples
  std::int64_t rows = 0;        // CSV rows written (to spec.out or SimulateSinks::csv)
  bool stopped = false;         // `stop` ended the run early
};

// What a run writes and keeps besides spec.out, and who watches it.
struct SimulateSinks {
  // The CSV when spec.out is empty (`platoon simulate` without --out: stdout); with spec.out
  // set the CSV goes to that file only.
  std::ostream* csv = nullptr;
  // The samples in memory (SampledRun::samples); false: only the CSV is written.
  bool keep_samples = true;
  // Called after every accepted step with the time it reached (the command line's progress
  // line); may be empty.
  std::function<void(double t)> progress;
};

// The one pipeline of `simulate` (the command line and the Python module): validates `spec`,
// simulates it and samples it on SampleTimes(t_end, dt) into memory and/or the CSV of
// `platoon simulate` (spec.out, committed unless stopped; else sinks.csv). `stop` is polled
// after every step. A diverged run or one at the step limit is a result: its samples end where
// it stopped.
SampledRun RunSimulation(const SimulationSpec& spec, const SimulateSinks& sinks,
                         const Stop& stop = {});
// RunSimulation(spec, {}, stop): the samples in memory, the CSV where spec.out is set.
SampledRun SimulateSampled(const SimulationSpec& spec, const Stop& stop = {});

// The text summary of `platoon simulate` (on stderr, without the newline): status, final time,
// integrator, steps, wall time and, with spec.out, the rows written there.
std::string SimulateSummary(const SimulationSpec& spec, const SampledRun& run);

}  // namespace platoon::commands
