#include "platoon/io/vehicle_table_file.h"

#include "platoon/common/input_file.h"

namespace platoon {

VehicleTable ReadVehicleTable(const std::string& path) {
  return ParseVehicleTable(ReadRegularFile("vehicle_params", path), path);
}

}  // namespace platoon
