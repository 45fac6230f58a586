#pragma once
// The model as used, in every command's --json, so that a run can be repeated: the scalars,
// the leader coupling, the per-vehicle values as resolved (file, lists, spread) and where they
// came from.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "platoon/model/platoon_params.h"
#include "platoon/model/vehicle_params.h"

namespace platoon::commands {

// Platoons with more followers than this write their per-vehicle values to a CSV file (when
// the command has an output file to put it beside) instead of into the JSON.
inline constexpr std::int64_t kMaxInlineVehicles = 1000;

// ToJson(used) (n, the scalars, leader_coupling, topology, order and "per_vehicle" {field:
// [one value per follower]} for the arrays in use), with
//   "vehicle_params": the --vehicle-params file that was read, or null;
//   "spread": {parameter: s} of the parameters drawn, or null; "seed": the seed of the draw.
// With more than kMaxInlineVehicles followers and a non-empty `vehicles_csv`, the arrays go to
// that file instead, as a --vehicle-params file (header vehicle, then one column per array in
// use; one row per follower; shortest round-trip numbers; written atomically), and
// "per_vehicle" gives way to "per_vehicle_csv", the file's path. Throws std::invalid_argument
// naming "out" when the file cannot be written.
nlohmann::json ModelJson(const PlatoonParams& used, const VehicleVariation& variation,
                         const std::string& vehicles_csv = {});

// Before a run: when ModelJson(used, ..., vehicles_csv) will write the arrays to
// `vehicles_csv`, throws now the std::invalid_argument it would throw then (a directory, a FIFO,
// an unwritable directory, an input of the run), so that no output is written by a run whose
// last output is refused.
void CheckVehiclesCsv(const PlatoonParams& used, const std::string& vehicles_csv);

// "<out>.vehicles.csv"; empty for an empty `out`.
std::string VehiclesCsvPath(const std::string& out);

}  // namespace platoon::commands
