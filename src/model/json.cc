#include "platoon/model/json.h"

#include <string>

namespace platoon {

nlohmann::json ToJson(const PlatoonParams& p) {
  return {{"n", p.n},
          {"friction", p.friction},
          {"gx", p.gx},
          {"gv", p.gv},
          {"rho_x", p.rho_x},
          {"rho_v", p.rho_v},
          {"topology", std::string(TopologyName(p.topology))},
          {"order", p.order}};
}

}  // namespace platoon
