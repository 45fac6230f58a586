#pragma once
// Internal: the bookkeeping both integrators' step loops share.

#include <chrono>
#include <cmath>
#include <vector>

#include "platoon/platoon_params.h"
#include "platoon/scenario.h"
#include "platoon/simulator.h"

namespace platoon::detail {

// max_i |z_0 - z_i| of the user's state y at t, or +inf when a position is not finite. Only
// positions are checked: a non-finite velocity or acceleration reaches them within one step.
inline double MaxSpacingError(const PlatoonParams& params, const Scenario& scenario, double t,
                              const std::vector<double>& y) {
  const std::int64_t m = params.vehicles();
  const double z0 = params.topology == Topology::kPath ? scenario.Leader(t).z : y[0];
  double worst = 0.0;
  bool finite = std::isfinite(z0);
  for (std::int64_t i = 1; i < m; ++i) {
    const double d = std::abs(z0 - y[i]);
    worst = d > worst ? d : worst;
    finite &= d <= HUGE_VAL;  // false for NaN
  }
  return finite ? worst : HUGE_VAL;
}

// After an accepted step whose largest spacing error is `worst`: records it and says whether
// the run stops here (diverged beyond `bound`, or the observer is done).
inline bool StopAfterStep(SimulationResult& result, double worst, double bound,
                          const StepObserver& observer) {
  result.max_abs_spacing_error = std::max(result.max_abs_spacing_error, worst);
  if (!(worst <= bound)) {
    result.status = SimulationStatus::kDiverged;
    return true;
  }
  return observer.Done();
}

inline void FinishRun(SimulationResult& result, double t, std::int64_t evaluations,
                      std::chrono::steady_clock::time_point wall_start) {
  result.t_final = t;
  result.stats.rhs_evaluations = evaluations;
  result.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

}  // namespace platoon::detail
