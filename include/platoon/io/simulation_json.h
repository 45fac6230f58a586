#pragma once
// JSON forms of simulation requests and results, for `--json` output and scripts.

#include <nlohmann/json.hpp>

#include "platoon/io/params_json.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"

namespace platoon {

nlohmann::json ToJson(const SimulationSpec& spec);  // every field, typed
nlohmann::json ToJson(const SolverStats& stats);
nlohmann::json ToJson(const SimulationResult& result);
// [{kind, vehicle, amplitude, t0, duration (pulse) or omega (sine), text}, ...].
nlohmann::json ToJson(const std::vector<Disturbance>& disturbances);

}  // namespace platoon
