#pragma once
// The right-hand side y' = M y of eq. overallSystemPath / eq. overallSystemCircle, applied in
// O(N) from the rows of the model's Coupling; no matrix is assembled.

#include <cstdint>
#include <optional>
#include <vector>

#include "platoon/model/coupling.h"
#include "platoon/model/family.h"
#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"

namespace platoon {

class PlatoonRhs {
 public:
  // `scenario` supplies the driven leader of the path topology and must outlive this object;
  // it is ignored for the circular topology, where vehicle 0 is a ring member.
  PlatoonRhs(const PlatoonParams& params, const Scenario& scenario);

  // Order 3, for each follower i (and every vehicle of the ring), with Coupling's rows:
  //   z_i''' = -a_i z_i'' - gx_i (Lx z)_i - gv_i (Lv z')_i
  // Order 2: z_i'' = -gx_i (Lx z)_i - gv_i (Lv z')_i. The path leader's z_0, z_0' are taken
  // from the scenario at time t, so the leader is exact whatever the integrator does.
  // The scenario's disturbances add their forcing (Disturbance::Forcing: d_j' to z_j''' for
  // order 3, d_j to z_j'' for order 2) to their vehicle's row; the jumps of z'' are the
  // driver's (Scenario::Jumps).
  void Evaluate(const double* y, double* dydt, double t) const {
    EvaluateRows(y, dydt, t, 0, params_.n);
  }
  // Any other member of the model family (PlatoonParams::paper_member() false) is evaluated by
  // FamilyModel::Evaluate on every row (its callers run without an active window).
  // Rows first..last (0 <= first <= last <= N) of every block of dydt alone, each computed
  // exactly as Evaluate computes it: the active window's form (active_window.h). The rows read
  // y at first - 1 .. last + 1 (cyclically on the ring); nothing else of dydt is written.
  void EvaluateRows(const double* y, double* dydt, double t, std::int64_t first,
                    std::int64_t last) const;

  // An integration segment starts at t (the driver's breakpoints include every switching time
  // of a disturbance): from now on whether a disturbance is on is decided at t, so that the
  // stages of a step that ends on a switching time see the force of the segment they belong
  // to. Before the first call it is decided at the time of each evaluation.
  void BeginSegment(double t) { segment_ = t; }

  void operator()(const std::vector<double>& y, std::vector<double>& dydt, double t) const {
    Evaluate(y.data(), dydt.data(), t);
  }

  const PlatoonParams& params() const { return params_; }
  const Coupling& coupling() const { return coupling_; }

 private:
  PlatoonParams params_;
  Coupling coupling_;
  std::optional<FamilyModel> family_;  // members other than the paper's
  const Scenario* scenario_;
  double segment_ = -1.0;  // < 0: no segment given
};

}  // namespace platoon
