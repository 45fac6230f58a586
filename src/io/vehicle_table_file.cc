#include "platoon/io/vehicle_table_file.h"

#include "platoon/common/input_file.h"

namespace platoon {

VehicleTable ReadVehicleTable(const std::string& path) {
  return ParseVehicleTable(path, ReadRegularFile("vehicle_params", path));
}

}  // namespace platoon
