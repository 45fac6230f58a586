#pragma once
// Gain and asymmetry design (Sections 7-8): the paper's proxy criterion and a simulation-based
// refinement, both under the Theorem's stability conditions tightened by a margin epsilon.

#include <functional>
#include <string>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

struct GainDesignProblem {
  double friction = 2.0;   // a [1/s], given by the vehicle
  double gain_max = 10.0;  // upper bound on gx and gv
  double epsilon = 0.1;    // margin subtracted from every strict inequality (eq. modStabCrit)
  void Validate() const;
};

struct GainDesign {
  bool feasible = false;
  bool converged = false;
  std::string message;  // why infeasible, or the solver's outcome
  double gx = 0.0, gv = 0.0, beta_v = 0.0, rho_v = 0.0;
  double criterion = 0.0;  // eq. finalCrit: 1/gx^2 + 2a / (gv^2 beta_v^2 gx)
  double jhat = 0.0;       // eq. jhat = 2a sqrt(criterion)
  double c_plus = 0.0, c_minus = 0.0;
  std::vector<std::string> active_constraints;  // constraints holding with equality at the optimum

  PlatoonParams Params(const PlatoonParams& base) const;  // base with gx, gv, rho_v set
};

// eq. finalCrit.
double DesignCriterion(double friction, double gx, double gv, double beta_v);

// Minimizes eq. finalCrit over (gx, gv, beta_v) subject to
//   gx >= eps, gv >= eps, a - gx/gv >= eps           (condition I, tightened)
//   beta_v <= (a gv - gx)/sqrt(2 gv^3) - eps          (condition III, eq. modStabCrit)
//   beta_v >= eps                                      (beta_v > 0: |c-| < |c+|)
//   gx, gv <= gain_max, beta_v <= 1                    (rho_v in [0, 1/2))
// rho_x = 1/2 (condition II) is implied. NLopt's SLSQP with analytic gradients from a grid
// of feasible starts; infeasible problems are detected beforehand and reported, not solved.
GainDesign OptimizeGains(const GainDesignProblem& problem);

struct SimulatedDesign {
  GainDesign proxy;              // the proxy optimum (the start)
  double proxy_total_abs_error;  // E(N) at the proxy optimum
  GainDesign best;               // the simulation-based optimum (criterion fields at its point)
  double total_abs_error = 0.0;  // E(N) at `best`
  int evaluations = 0;
  double improvement = 0.0;  // 1 - E(best) / E(proxy)
};

// Minimizes the simulated total absolute error E(N) (eq. totalAbsError) of the leader step with
// NLopt's derivative-free COBYLA under the same constraints, starting from the proxy optimum.
// `stop` (may be empty) is polled after every simulation step; once it returns true the
// search ends early and the result means nothing.
SimulatedDesign OptimizeSimulated(const GainDesignProblem& problem, std::int64_t n,
                                  int max_evaluations = 60, const std::function<bool()>& stop = {});

}  // namespace platoon
