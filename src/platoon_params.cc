#include "platoon/platoon_params.h"

#include <fmt/format.h>

#include "platoon/validation.h"

namespace platoon {

std::string_view TopologyName(Topology topology) {
  return topology == Topology::kPath ? "path" : "circular";
}

Topology ParseTopology(std::string_view text, std::string_view field) {
  if (text == "path") return Topology::kPath;
  if (text == "circular") return Topology::kCircular;
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be \"path\" or \"circular\"");
}

void PlatoonParams::Validate() const {
  RequireAtLeast("n", n, 1);
  if (order != 2 && order != 3) ThrowInvalid("order", fmt::format("{}", order), "must be 2 or 3");
  RequireFinite("friction", friction);
  RequireFinite("gx", gx);
  RequireFinite("gv", gv);
  RequireInRange("rho_x", rho_x, 0.0, 1.0);
  RequireInRange("rho_v", rho_v, 0.0, 1.0);
}

}  // namespace platoon
