#include "platoon/commands/model_json.h"

#include <fmt/format.h>

#include <vector>

#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/io/params_json.h"

namespace platoon::commands {
namespace {

bool WritesVehiclesCsv(const PlatoonParams& used, const std::string& vehicles_csv) {
  return !used.per_vehicle.empty() && used.n > kMaxInlineVehicles && !vehicles_csv.empty();
}

}  // namespace

void CheckVehiclesCsv(const PlatoonParams& used, const std::string& vehicles_csv) {
  if (WritesVehiclesCsv(used, vehicles_csv)) OutputFile probe(vehicles_csv, "out");
}

nlohmann::json ModelJson(const PlatoonParams& used, const VehicleVariation& variation,
                         const std::string& vehicles_csv) {
  nlohmann::json j = ToJson(used);
  j["vehicle_params"] = variation.table.source.empty()
                            ? nlohmann::json(nullptr)  // no file (set_vehicle rows only)
                            : nlohmann::json(variation.table.source);
  if (variation.spread.empty()) {
    j["spread"] = nullptr;
  } else {
    nlohmann::json spread = nlohmann::json::object();
    for (VehicleParam p : kVehicleParams) {
      if (variation.spread[p] != 0.0)
        spread[std::string(VehicleParamName(p))] = variation.spread[p];
    }
    j["spread"] = spread;
  }
  j["seed"] = variation.seed;
  if (!WritesVehiclesCsv(used, vehicles_csv)) return j;

  std::vector<VehicleParam> columns;
  for (VehicleParam p : kVehicleParams) {
    if (!ArrayOf(used.per_vehicle, p).empty()) columns.push_back(p);
  }
  OutputFile file(vehicles_csv, "out");
  std::ostream& os = file.stream();
  os << "vehicle";
  for (VehicleParam p : columns) os << ',' << VehicleParamName(p);
  os << '\n';
  for (std::int64_t i = 1; i <= used.n; ++i) {
    os << i;
    for (VehicleParam p : columns) {
      os << ',' << FormatNumber(ArrayOf(used.per_vehicle, p)[static_cast<std::size_t>(i - 1)]);
    }
    os << '\n';
  }
  file.Commit();
  j.erase("per_vehicle");
  j["per_vehicle_csv"] = vehicles_csv;
  return j;
}

std::string VehiclesCsvPath(const std::string& out) {
  return out.empty() ? std::string() : out + ".vehicles.csv";
}

}  // namespace platoon::commands
