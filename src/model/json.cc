#include "platoon/model/json.h"

#include <string>
#include <utility>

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
  if (!p.per_vehicle.empty()) {
    nlohmann::json arrays = nlohmann::json::object();
    const VehicleArrays& a = p.per_vehicle;
    for (const auto& [name, values] : {std::pair{"friction", &a.friction},
                                       {"gx", &a.gx},
                                       {"gv", &a.gv},
                                       {"rho_x", &a.rho_x},
                                       {"rho_v", &a.rho_v}}) {
      if (!values->empty()) arrays[name] = *values;
    }
    j["per_vehicle"] = arrays;
  }
  return j;
}

}  // namespace platoon
