#include "platoon/io/params_json.h"

#include <string>
#include <utility>

#include "platoon/model/vehicle_params.h"

namespace platoon {

nlohmann::json ToJson(const PlatoonParams& p) {
  nlohmann::json j = {{"n", p.n},
                      {"friction", p.friction},
                      {"gx", p.gx},
                      {"gv", p.gv},
                      {"rho_x", p.rho_x},
                      {"rho_v", p.rho_v},
                      {"leader_coupling", p.leader_coupling},
                      {"topology", std::string(TopologyName(p.topology))},
                      {"order", p.order}};
  if (!p.paper_member()) {  // the family's fields (model/family.h); absent for the paper's
    j["plant"] = std::string(PlantName(p.plant));
    if (p.plant == Plant::kLag) j["tau"] = p.tau;
    j["headway"] = p.headway;
    j["look_ahead"] = p.look_ahead;
    if (!p.look_ahead_weights.empty()) j["look_ahead_weights"] = p.look_ahead_weights;
    j["feedforward"] = p.feedforward;
    if (p.delayed()) {
      j["sensing_delay"] = p.sensing_delay;
      j["comm_delay"] = p.comm_delay;
      j["actuation_delay"] = p.actuation_delay;
    }
  }
  if (!p.per_vehicle.empty()) {
    nlohmann::json arrays = nlohmann::json::object();
    for (VehicleParam q : kVehicleParams) {
      const std::vector<double>& values = ArrayOf(p.per_vehicle, q);
      if (!values.empty()) arrays[std::string(VehicleParamName(q))] = values;
    }
    j["per_vehicle"] = arrays;
  }
  return j;
}

}  // namespace platoon
