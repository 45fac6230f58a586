#pragma once
// JSON forms of parameters and results, for `--json` output and scripts.

#include <nlohmann/json.hpp>

#include "platoon/platoon_params.h"
#include "platoon/simulation_spec.h"
#include "platoon/simulator.h"
#include "platoon/transient.h"

namespace platoon {

nlohmann::json ToJson(const PlatoonParams& params);
nlohmann::json ToJson(const SimulationSpec& spec);  // every field, typed
nlohmann::json ToJson(const SolverStats& stats);
nlohmann::json ToJson(const SimulationResult& result);
// {"predicted": {...}, "measured": {...}, "relative_errors": {...}} of `platoon transient`.
nlohmann::json ToJson(const TransientReport& report);

}  // namespace platoon
