#pragma once
// Internal to the simulation layer: the rational method (rational_integrator.h) on a member of
// the model family other than the paper's (family_rational_stepper.cc).

#include <memory>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/solver.h"
#include "platoon/simulation/stepper.h"

namespace platoon::rational_detail {

// The same method (the constants of RationalMethod, the error estimate, the step-size control
// and the quintic Hermite dense output of the paper's stepper) on the family member's full
// linear system y' = A y + B C(t) in the user's frame, with the leader's C = (z_0, z_0', z_0'')
// as the augmented states C' = (z_0', z_0'', 0) on each segment; no far field, and an active
// window only on one-way paths at rest beyond their initial support
// (family_rational_stepper.cc). Each solve (I - s A) eliminates every vehicle's chain to one
// unknown per vehicle (its z'' for order 3, z' for order 2, U with feedforward): a banded
// system with look-ahead r sub-diagonals and one super-diagonal, factored once per step size
// with partial pivoting, so a step costs O(N r); on a one-way path the system is lower
// triangular and one forward sweep solves it (family_one_way_sweep.h). The tolerances apply to
// the user's state, as for dopri5.
//
// `solve`: kFastest takes the sweep on a one-way path and the banded solve elsewhere; kBanded
// the banded solve throughout (the sweep's reference in the tests).
enum class FamilySolve { kFastest, kBanded };
std::unique_ptr<Stepper> MakeFamilyRationalStepper(const PlatoonParams& params,
                                                   const Scenario& scenario,
                                                   const SolverOptions& options,
                                                   FamilySolve solve = FamilySolve::kFastest);

}  // namespace platoon::rational_detail
