#pragma once
// The inputs a time-domain run (simulate, transient, a sweep's transient metrics) refuses up
// front because it would only crawl: the step control shrinks the step to the fastest time
// scale of the model, or to what the tolerance asks, and an absurd value (gv = 1e308,
// rtol = 1e-300, a sine disturbance with W = 1e15) ends in 10^8 tiny steps or a step that no
// longer moves t. The library's Simulate still takes them (and reports step_underflow or
// step_limit); these rules are for the inputs a user gives.

#include <vector>

#include "platoon/model/disturbance.h"
#include "platoon/model/platoon_params.h"
#include "platoon/simulation/solver.h"

namespace platoon {

// The smallest relative tolerance: about 100 units in the last place of a double (2.2e-16).
// A smaller one asks the error estimate for digits that the arithmetic of one step loses.
inline constexpr double kMinRelativeTolerance = 1e-14;

// The largest magnitude of a rate-setting parameter: the friction a [1/s], the gains gx, gv,
// the leader coupling W (scalars and per vehicle) and a sine disturbance's angular frequency
// [rad/s]. The fastest rate of the model grows with each of them (a with a, the closed loop's
// roots with the gains, at most in proportion); at 1e6 its time scale stays above about a
// microsecond, so that the default horizons need at most some 10^7 steps. The paper's values
// are below 20.
inline constexpr double kMaxRate = 1e6;

// Throws std::invalid_argument "<field> = <value> is invalid: <rule>" for the first input
// beyond these limits: rtol < kMinRelativeTolerance, or a rate-setting parameter (above) of
// magnitude > kMaxRate.
void RequireTractableRun(const PlatoonParams& params, const std::vector<Disturbance>& disturbances,
                         const SolverOptions& solver);

}  // namespace platoon
