#pragma once
// `simulate`: one scenario integrated with error control, its trajectories sampled on a time
// grid (to a CSV file, or into memory), and the --json summary.

#include <nlohmann/json.hpp>

#include <cstdint>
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
  SampledTrajectories samples;
  bool stopped = false;  // `stop` ended the run early
};

// Validates `spec` and simulates it, sampling into memory; when spec.out is set the CSV of
// `platoon simulate` is written there as well (committed unless stopped). A diverged run or
// one at the step limit is a result: its samples end where it stopped.
SampledRun SimulateSampled(const SimulationSpec& spec, const Stop& stop = {});

}  // namespace platoon::commands
