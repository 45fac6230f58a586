#pragma once
// Adaptive, error-controlled integration of a platoon scenario with dense output.
//
// Two integrators, both with step-size control on |err_i| <= atol + rtol |y_i| (max norm):
// - dopri5 (the reference, any case): Boost.Odeint's Dormand-Prince 5(4) pair
//   (runge_kutta_dopri5) inside odeint's controlled stepper, with the pair's continuous
//   extension as dense output; the right-hand side is PlatoonRhs.
// - rational (path platoon, leader without acceleration): an L-stable order-6 method on the
//   linear error dynamics, with quintic Hermite dense output; see rational_integrator.h.
//   Its tolerances apply to the spacing errors e_i and their derivatives.

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/dense_output.h"
#include "platoon/simulation/solver.h"

namespace platoon {

// Integrates `scenario` for `params` on [0, t_end] with options.integrator. Invalid input
// throws std::invalid_argument; numerical outcomes are in the result.
SimulationResult Simulate(const PlatoonParams& params, const Scenario& scenario, double t_end,
                          const SolverOptions& options, StepObserver& observer);

}  // namespace platoon
