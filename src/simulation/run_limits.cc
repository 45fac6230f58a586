#include "platoon/simulation/run_limits.h"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <string_view>

#include "platoon/common/validation.h"

namespace platoon {
namespace {

void RequireRate(std::string_view field, double value) {
  if (std::abs(value) > kMaxRate) {
    ThrowInvalid(field, value,
                 "must be at most 1e6 in magnitude in a time-domain run: the model's fastest rate "
                 "grows with it, and beyond 1e6 its time scale falls below about a microsecond, "
                 "so that the step control would crawl through more than 10^8 steps");
  }
}

void RequireRates(std::string_view name, double scalar, const std::vector<double>& values) {
  RequireRate(name, scalar);
  for (std::size_t k = 0; k < values.size(); ++k) {
    RequireRate(fmt::format("{}[vehicle {}]", name, k + 1), values[k]);
  }
}

}  // namespace

void RequireTractableRun(const PlatoonParams& params, const std::vector<Disturbance>& disturbances,
                         const SolverOptions& solver) {
  if (solver.rtol < kMinRelativeTolerance) {
    ThrowInvalid("rtol", solver.rtol,
                 "must be >= 1e-14: about 100 units in the last place of a double, below which "
                 "the error estimate asks for digits the arithmetic does not hold, and the steps "
                 "would only shrink");
  }
  RequireRates("friction", params.friction, params.per_vehicle.friction);
  RequireRates("gx", params.gx, params.per_vehicle.gx);
  RequireRates("gv", params.gv, params.per_vehicle.gv);
  RequireRate("leader_coupling", params.leader_coupling);
  for (const Disturbance& d : disturbances) {
    if (d.kind != DisturbanceKind::kSine || std::abs(d.p) <= kMaxRate) continue;
    ThrowInvalid("disturbance", fmt::format("\"{}\"", d.Text()),
                 "the angular frequency W of a sine must be at most 1e6 rad/s in a time-domain "
                 "run: the step follows the sine's period, and beyond 1e6 the run would crawl "
                 "through more than 10^8 steps");
  }
}

}  // namespace platoon
