#pragma once
// The options, statistics and outcome of an integration, shared by every integrator.

#include <cstdint>
#include <string_view>

#include "platoon/model/platoon_params.h"

namespace platoon {

enum class SimulationStatus {
  kCompleted,  // reached t_end
  kDiverged,   // max_i |e_i| exceeded the divergence bound, or the state became non-finite
  kStepLimit,  // max_steps accepted steps were not enough to reach t_end
  // The error control shrank the step below the resolution of t (t + h == t) or to zero: the
  // tolerances cannot be met in double (values or rates beyond its range, a stiffness the
  // integrator cannot follow); the run ends where the step vanished.
  kStepUnderflow,
};

// "completed", "diverged", "step_limit", "step_underflow": the word of every output.
std::string_view StatusName(SimulationStatus status);
// One sentence on what a status that is not kCompleted means (empty for kCompleted).
std::string_view StatusMeaning(SimulationStatus status);

enum class Integrator {
  kAuto,      // rational where it applies (RationalIntegratorApplies) and rtol >= 1e-11,
              // else dopri5 (with delays: dopri5 by the method of steps, delay_integrator.h)
  kDopri5,    // Boost.Odeint Dormand-Prince 5(4): any topology and scenario; the reference
  kRational,  // L-stable order-6 rational method of rational_integrator.h: linear cases only,
              // no delays
};

std::string_view IntegratorName(Integrator integrator);  // "auto", "dopri5", "rational"
Integrator ParseIntegrator(std::string_view field, std::string_view text);

struct SolverOptions {
  double rtol = 1e-8;
  double atol = 1e-8;
  // Stop as diverged once max_i |z_0 - z_i| exceeds this bound [m]; 0 means 1e6 N, a
  // heuristic that AnalyzeTransient lifts for a platoon stable for its N (transient.h).
  double divergence_bound = 0.0;
  std::int64_t max_steps = 100'000'000;
  Integrator integrator = Integrator::kAuto;
  // Integrate only the vehicles the motion has reached (active_window.h, stepper.h); false
  // integrates every vehicle throughout (the reference the window is tested against).
  bool active_window = true;
  // The rational method's solves on the path with the accumulation fused into the sweeps
  // (ErrorDynamics::SolvePath); false runs them as separate passes, bitwise the same: the
  // reference that bench_large compares against. Not a user option.
  bool fuse_passes = true;
  // Delayed runs (delay_integrator.h): true (the default) lets steps pass the smallest delay,
  // the delayed values inside the step read from its own continuous extension by fixed-point
  // sweeps; false caps every step at the smallest delay (the plain method of steps, no
  // iteration), the reference the sweeps are tested against. Not a user option.
  bool delay_overlap = true;

  void Validate() const;
  double EffectiveBound(const PlatoonParams& params) const;
};

struct SolverStats {
  Integrator integrator = Integrator::kDopri5;  // the one that ran (never kAuto)
  std::int64_t steps = 0;                       // accepted steps
  std::int64_t rejected_steps = 0;              // steps rejected by the error control
  std::int64_t rhs_evaluations = 0;             // applications of the right-hand side (or of M)
  std::int64_t linear_solves = 0;               // tridiagonal solves (rational integrator only)
  std::int64_t window_vehicles = 0;             // the active window's size at the end
  std::int64_t window_rows = 0;                 // sum over accepted steps of the window's size
  // Delayed runs (delay_integrator.h): the peak memory of the history, 40 bytes per state
  // component per step kept, and the peak number of steps kept; 0 without delays.
  std::int64_t history_bytes = 0;
  std::int64_t history_steps = 0;
  double wall_seconds = 0.0;
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kCompleted;
  double t_final = 0.0;                // t_end, or the time at which the run stopped
  double max_abs_spacing_error = 0.0;  // max over accepted steps and vehicles of |e_i|
  SolverStats stats;
};

}  // namespace platoon
