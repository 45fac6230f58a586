#include "platoon/model/platoon_params.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "platoon/common/validation.h"

namespace platoon {

std::string_view TopologyName(Topology topology) {
  return topology == Topology::kPath ? "path" : "circular";
}

Topology ParseTopology(std::string_view field, std::string_view text) {
  if (text == "path") return Topology::kPath;
  if (text == "circular") return Topology::kCircular;
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be \"path\" or \"circular\"");
}

std::string_view PlantName(Plant plant) { return plant == Plant::kLag ? "lag" : "paper"; }

Plant ParsePlant(std::string_view field, std::string_view text) {
  if (text == "paper") return Plant::kPaper;
  if (text == "lag") return Plant::kLag;
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be \"paper\" or \"lag\"");
}

bool PlatoonParams::paper_member() const {
  const bool unit_weight =
      look_ahead_weights.empty() || (look_ahead_weights.size() == 1 && look_ahead_weights[0] == 1);
  return plant == Plant::kPaper && headway == 0 && look_ahead == 1 && unit_weight && !feedforward &&
         !delayed();
}

bool PlatoonParams::delayed() const { return max_delay() > 0; }

namespace {

// The three delay kinds of a platoon, each with its scalar and per-vehicle values.
struct DelayKindValues {
  std::string_view field;
  double scalar;
  const std::vector<double>& values;
  // The largest of the kind (NaN stays out: Validate names it).
  double largest() const {
    double m = scalar > 0 ? scalar : 0.0;
    for (double v : values) m = std::max(m, v);
    return m;
  }
};

std::array<DelayKindValues, 3> DelayKinds(const PlatoonParams& p) {
  return {{{"sensing_delay", p.sensing_delay, p.per_vehicle.sensing_delay},
           {"comm_delay", p.comm_delay, p.per_vehicle.comm_delay},
           {"actuation_delay", p.actuation_delay, p.per_vehicle.actuation_delay}}};
}

}  // namespace

PlatoonParams::DelayRef PlatoonParams::first_delay() const {
  for (const DelayKindValues& k : DelayKinds(*this)) {
    if (const double m = k.largest(); m > 0) return {k.field, m};
  }
  return {};
}

double PlatoonParams::max_delay() const {
  double m = 0.0;
  for (const DelayKindValues& k : DelayKinds(*this)) m = std::max(m, k.largest());
  return m;
}

void PlatoonParams::Validate() const {
  RequireAtLeast("n", n, 1);
  if (order != 2 && order != 3) ThrowInvalid("order", fmt::format("{}", order), "must be 2 or 3");
  // Every analysis keeps a few dozen vectors of the state (the integrators' stages, the dense
  // output, the factorizations): refused up front rather than killed by the system mid-run.
  RequireMemory("n", fmt::format("{}", n),
                kStateVectors * 8.0 * blocks() * (static_cast<double>(n) + 1.0),
                fmt::format("the state ({} vectors of order (N + 1) doubles)", kStateVectors));
  RequireFinite("friction", friction);
  RequireFinite("gx", gx);
  RequireFinite("gv", gv);
  RequireInRange("rho_x", rho_x, 0.0, 1.0);
  RequireInRange("rho_v", rho_v, 0.0, 1.0);
  RequireFinite("leader_coupling", leader_coupling);
  if (leader_coupling < 0) ThrowInvalid("leader_coupling", leader_coupling, "must be >= 0");
  if (leader_coupling != 0 && topology != Topology::kPath) {
    ThrowInvalid("leader_coupling", leader_coupling,
                 "needs topology \"path\" (a ring has no leader to measure)");
  }
  ValidateFamily();
  const auto check = [&](std::string_view name, const std::vector<double>& values, double lo,
                         double hi) {
    if (values.empty()) return;
    if (static_cast<std::int64_t>(values.size()) != n) {
      ThrowInvalid(name, fmt::format("[{} values]", values.size()),
                   fmt::format("must hold one value per follower, n = {}", n));
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      const std::string field = fmt::format("{}[vehicle {}]", name, k + 1);
      if (lo <= hi) {
        RequireInRange(field, values[k], lo, hi);
      } else {
        RequireFinite(field, values[k]);
      }
    }
  };
  check("friction", per_vehicle.friction, 1.0, 0.0);
  check("gx", per_vehicle.gx, 1.0, 0.0);
  check("gv", per_vehicle.gv, 1.0, 0.0);
  check("rho_x", per_vehicle.rho_x, 0.0, 1.0);
  check("rho_v", per_vehicle.rho_v, 0.0, 1.0);
  check("tau", per_vehicle.tau, 1.0, 0.0);
  check("sensing_delay", per_vehicle.sensing_delay, 0.0, kMaxDelay);
  check("comm_delay", per_vehicle.comm_delay, 0.0, kMaxDelay);
  check("actuation_delay", per_vehicle.actuation_delay, 0.0, kMaxDelay);
  for (std::size_t k = 0; k < per_vehicle.tau.size(); ++k) {
    RequirePositive(fmt::format("tau[vehicle {}]", k + 1), per_vehicle.tau[k]);
  }
}

// The combinations the family defines (model/family.h); any other is refused with the reason.
void PlatoonParams::ValidateFamily() const {
  RequirePositive("tau", tau);
  ValidateDelays();
  RequireFinite("headway", headway);
  if (headway < 0) ThrowInvalid("headway", headway, "must be >= 0");
  if (look_ahead < 1 || look_ahead > 3) {
    ThrowInvalid("look_ahead", fmt::format("{}", look_ahead), "must be 1, 2 or 3");
  }
  if (!look_ahead_weights.empty()) {
    const std::string text = fmt::format("{}", fmt::join(look_ahead_weights, ","));
    if (static_cast<int>(look_ahead_weights.size()) != look_ahead) {
      ThrowInvalid("look_ahead_weights", text,
                   fmt::format("must hold one weight per predecessor, look_ahead = {}", look_ahead));
    }
    double sum = 0.0;
    for (double w : look_ahead_weights) {
      if (!std::isfinite(w) || w < 0) ThrowInvalid("look_ahead_weights", text, "must be >= 0");
      sum += w;
    }
    if (!(sum > 0)) ThrowInvalid("look_ahead_weights", text, "must not all be 0");
  }
  if (topology == Topology::kCircular && !paper_member()) {
    const char* rule = "is not defined on the ring (topology circular), which takes the paper's "
                       "member only";
    if (plant != Plant::kPaper) ThrowInvalid("plant", fmt::format("\"{}\"", PlantName(plant)), rule);
    if (headway != 0) ThrowInvalid("headway", headway, rule);
    if (feedforward) ThrowInvalid("feedforward", "true", rule);
    ThrowInvalid("look_ahead", fmt::format("{}", look_ahead), rule);
  }
  if (order == 2) {
    const char* rule = "is not defined for order 2 (the double integrator x'' = U)";
    if (plant != Plant::kPaper) ThrowInvalid("plant", fmt::format("\"{}\"", PlantName(plant)), rule);
    if (headway != 0) ThrowInvalid("headway", headway, rule);
    if (feedforward) ThrowInvalid("feedforward", "true", rule);
  }
  if (feedforward) {
    if (plant != Plant::kLag) {
      ThrowInvalid("feedforward", "true", "needs plant = \"lag\" (Ploeg's CACC)");
    }
    if (!(headway > 0)) ThrowInvalid("feedforward", "true", "needs headway > 0 (h U' = -U + ...)");
  }
}

// The delays of model/platoon_params.h, where the family's text defines them.
void PlatoonParams::ValidateDelays() const {
  const std::string rule = fmt::format("must be in [0, {}] s", kMaxDelay);
  for (const DelayKindValues& k : DelayKinds(*this)) {
    if (!(k.scalar >= 0 && k.scalar <= kMaxDelay)) ThrowInvalid(k.field, k.scalar, rule);
  }
  for (const DelayKindValues& k : DelayKinds(*this)) {
    const double largest = k.largest();
    if (largest == 0) continue;
    if (topology == Topology::kCircular) {
      ThrowInvalid(k.field, largest,
                   "delays are defined on the model family's path (the ring takes the paper's "
                   "undelayed member only)");
    }
    if (k.field == "comm_delay" && !feedforward) {
      ThrowInvalid(k.field, largest,
                   "delays the feedforward signal F_{i-1}: needs feedforward = true");
    }
    if (k.field == "actuation_delay" && order == 2) {
      ThrowInvalid(k.field, largest,
                   "is defined for the order-3 plants (c' = U(t - phi), tau al' = -al + U(t - phi)), "
                   "not for order 2");
    }
  }
}

VehicleParams PlatoonParams::Vehicle(std::int64_t i) const {
  const auto pick = [i](const std::vector<double>& values, double scalar) {
    return i >= 1 && !values.empty() ? values[static_cast<std::size_t>(i - 1)] : scalar;
  };
  return {pick(per_vehicle.friction, friction), pick(per_vehicle.gx, gx),
          pick(per_vehicle.gv, gv),       pick(per_vehicle.rho_x, rho_x),
          pick(per_vehicle.rho_v, rho_v), pick(per_vehicle.tau, tau),
          pick(per_vehicle.sensing_delay, sensing_delay), pick(per_vehicle.comm_delay, comm_delay),
          pick(per_vehicle.actuation_delay, actuation_delay)};
}

bool PlatoonParams::identical() const {
  const auto same = [](const std::vector<double>& values, double scalar) {
    for (double v : values) {
      if (v != scalar) return false;
    }
    return true;
  };
  return same(per_vehicle.friction, friction) && same(per_vehicle.gx, gx) &&
         same(per_vehicle.gv, gv) && same(per_vehicle.rho_x, rho_x) &&
         same(per_vehicle.rho_v, rho_v) && same(per_vehicle.tau, tau) &&
         same(per_vehicle.sensing_delay, sensing_delay) && same(per_vehicle.comm_delay, comm_delay) &&
         same(per_vehicle.actuation_delay, actuation_delay);
}

}  // namespace platoon
