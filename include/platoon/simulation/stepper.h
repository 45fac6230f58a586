#pragma once
// The interface between the one step-loop driver (Simulate, simulator.cc) and an integrator.
// The driver owns time, the leader's segments (profile breakpoints), clamping to them, the step
// counts and limits, blow-up detection and the observer; a stepper owns its state, its error
// control and the continuous extension of its last step.

#include <cmath>
#include <memory>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/dense_output.h"
#include "platoon/simulation/solver.h"

namespace platoon {

class Stepper {
 public:
  virtual ~Stepper() = default;

  // The user's state (blocks of N+1 as in SystemMatrix) at the end of the last accepted step
  // (the initial state before the first).
  virtual const std::vector<double>& state() const = 0;

  // A segment on which the leader's acceleration is constant and every disturbance is on or
  // off throughout starts at t (the first at t = 0, then every breakpoint): the stepper
  // restarts whatever it carries across steps.
  virtual void BeginSegment(double t) = 0;

  // Adds the jumps (Scenario::Jumps) to the current state; the driver calls it at a breakpoint,
  // before BeginSegment.
  virtual void Jump(const std::vector<StateJump>& jumps) = 0;

  struct Trial {
    bool accepted = false;
    double h_next = 0.0;  // the step the error control suggests next (after a rejection: retry)
  };
  // Tries the step from t (the current time) to t_new = t + h; t_new is passed so that a step
  // clamped to a breakpoint ends exactly on it. After an accepted trial, step() is that step's
  // continuous extension until Advance() makes its end the current state.
  virtual Trial TryStep(double t, double h, double t_new) = 0;
  virtual const DenseStep& step() const = 0;
  virtual void Advance() = 0;

  // The integrator that ran and its work counts (rhs_evaluations, linear_solves).
  virtual void Report(SolverStats& stats) const = 0;

  // The longest step the method may take (the method of steps: the smallest delay).
  virtual double max_step() const { return HUGE_VAL; }
};

// Boost.Odeint's controlled runge_kutta_dopri5 with its continuous extension: any case.
std::unique_ptr<Stepper> MakeDopri5Stepper(const PlatoonParams& params, const Scenario& scenario,
                                           const SolverOptions& options);

// The delayed platoon (PlatoonParams::delayed()): Dormand-Prince 5(4) by the method of steps
// (delay_integrator.h). Throws std::invalid_argument for a history beyond kMaxHistorySamples.
std::unique_ptr<Stepper> MakeDelayStepper(const PlatoonParams& params, const Scenario& scenario,
                                          const SolverOptions& options);

// The rational method of rational_integrator.h. Throws std::invalid_argument when
// RationalIntegratorApplies() is false.
std::unique_ptr<Stepper> MakeRationalStepper(const PlatoonParams& params,
                                             const Scenario& scenario,
                                             const SolverOptions& options);

}  // namespace platoon
