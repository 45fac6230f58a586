#pragma once
// The --vehicle-params file: a CSV table of per-vehicle values (model/vehicle_params.h parses
// its text).

#include <string>

#include "platoon/model/vehicle_params.h"

namespace platoon {

// Reads and parses the file (ParseVehicleTable, its path as the source); one that does not
// exist, is not a regular file or cannot be read throws
// "vehicle_params = "<path>" is invalid: <reason>".
VehicleTable ReadVehicleTable(const std::string& path);

}  // namespace platoon
