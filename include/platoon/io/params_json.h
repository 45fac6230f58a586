#pragma once
// JSON form of the model parameters, for `--json` output and scripts.

#include <nlohmann/json.hpp>

#include "platoon/model/platoon_params.h"

namespace platoon {

// The scalars, and "per_vehicle" {field: [one value per follower]} when any are given.
nlohmann::json ToJson(const PlatoonParams& params);

}  // namespace platoon
