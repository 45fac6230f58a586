#pragma once
// JSON form of the model parameters, for `--json` output and scripts.

#include <nlohmann/json.hpp>

#include "platoon/model/platoon_params.h"

namespace platoon {

nlohmann::json ToJson(const PlatoonParams& params);

}  // namespace platoon
