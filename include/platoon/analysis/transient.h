#pragma once
// Predicted and measured transients of the leader step (Section 6, Theorem
// velocities-3rd-order; Section 7, eqs. totalAbsError and totalErrEst).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "platoon/analysis/wave_speeds.h"
#include "platoon/model/platoon_params.h"
#include "platoon/simulation/simulator.h"

namespace platoon {

struct TransientOptions {
  int amplitudes = 3;        // K: measure A_1..A_K
  double error_rtol = 1e-6;  // relative accuracy asked of E (the tail criterion)
  double horizon = 0.0;      // latest simulated time [s]; 0: 400 predicted half periods
  SolverOptions solver;      // rtol = atol = 1e-8 by default
  // Forces on single vehicles during the leader step (model/disturbance.h). T, A_k and E are
  // measured as without them; the predictions, which are for the undisturbed step, are then
  // absent with the reason.
  std::vector<Disturbance> disturbances;

  void Validate() const;
};

// Every quantity below is measured only when status is kCompleted; otherwise (diverged, step
// limit, step underflow) T, A_k and E are absent: half_period_found false, the vectors empty,
// total_abs_error and tail_estimate NaN, converged false.
struct TransientMeasurement {
  SimulationStatus status = SimulationStatus::kCompleted;
  // Half period T: the smallest t > 0 with z_N(t) - z_0(t) = 0, the first root of the
  // dense-output polynomial of e_N, located by bisection to the last bit of the step's theta.
  bool half_period_found = false;
  double half_period = 0.0;
  // A_k = max over [(k-1) T, k T] of |z_0 - z_N|, maximized over the polynomial's critical
  // points; only complete windows are reported.
  std::vector<double> amplitudes;
  std::vector<double> amplitude_ratios;  // A_{k+1} / A_k
  // E = sum_{i=1..N} integral_0^t_final |e_i| dt: each step's continuous extension of e_i is a
  // quintic that is integrated exactly in absolute value (split at its roots when its
  // Bernstein coefficients change sign, so no sign change is missed).
  double total_abs_error = 0.0;
  // Estimate of the neglected integral beyond t_final: W r / (1 - r), W the last window's
  // integral and r the larger of the last two window-to-window ratios (geometric decay).
  double tail_estimate = 0.0;
  bool converged = false;  // the tail estimate fell below error_rtol * E before the horizon
  double t_final = 0.0;
  SolverStats stats;
};

struct TransientRelativeErrors {
  // eq. relative_error_verif: theta = ln |chi_pred / chi_meas - 1| (natural logarithm);
  // NaN where the measurement is missing.
  double first_amplitude = 0.0;
  std::vector<double> amplitude_ratios;  // for A_2/A_1, A_3/A_2, ...
  double half_period = 0.0;
};

struct TransientReport {
  // The predictions of Theorem velocities-3rd-order and eq. totalErrEst where they apply
  // (SignalVelocitiesApply); otherwise absent, with the reason in prediction_reason.
  std::optional<TransientPrediction> predicted;
  std::string prediction_reason;
  TransientMeasurement measured;
  // Present with the predictions.
  std::optional<TransientRelativeErrors> relative_errors;
};

// The divergence bound [m] of a leader step whose platoon is stable for its N: only numbers
// that approach the double range stop it (E <= N horizon bound stays far below 1e308).
inline constexpr double kStableDivergenceBound = 1e200;

// Simulates the leader step (unit velocity) of the path platoon and measures its transient.
// With the automatic divergence bound (options.solver.divergence_bound = 0: 1e6 N, a
// heuristic), a run that exceeds it is measured to the end when the platoon is stable for this
// N, every pole of the path's followers in the open left half plane (DecideFrequencyStability
// for the paper's member, milliseconds; DecideFamilyStability for the others): it runs again
// with kStableDivergenceBound, since a stable platoon's transient can grow exponentially in N
// before it decays, and its E is finite (gx = 8.3, rho_v = 0.34, N = 1200: max |e| above
// 1.2e9 m, ||T_0N||_inf = 1.5e12, E = 2.781e13 m s). An unstable or undecided platoon stops
// at the heuristic bound (status diverged), as does every run whose bound the caller set.
// The circular topology is rejected with the reason of TransientApplies() (its vehicle 0 is
// not a driven leader). `stop` (may be empty) is polled after every step; when it returns true
// the run ends there and the report holds what was measured up to then (converged false).
TransientReport AnalyzeTransient(const PlatoonParams& params, const TransientOptions& options,
                                 const std::function<bool()>& stop = {});

}  // namespace platoon
