#pragma once
// JSON form of the transient analysis, for `--json` output and scripts.

#include <nlohmann/json.hpp>

#include "platoon/analysis/transient.h"
#include "platoon/io/simulation_json.h"

namespace platoon {

// {"predicted": {...}, "measured": {...}, "relative_errors": {...}} of `platoon transient`.
nlohmann::json ToJson(const TransientReport& report);

}  // namespace platoon
