#pragma once
// The right-hand side y' = M y of eq. overallSystemPath / eq. overallSystemCircle, applied in
// O(N) from the rows of the model's Coupling; no matrix is assembled.

#include <cstdint>
#include <vector>

#include "platoon/model/coupling.h"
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
  void Evaluate(const double* y, double* dydt, double t) const;

  void operator()(const std::vector<double>& y, std::vector<double>& dydt, double t) const {
    Evaluate(y.data(), dydt.data(), t);
  }

  const PlatoonParams& params() const { return params_; }
  const Coupling& coupling() const { return coupling_; }

 private:
  PlatoonParams params_;
  Coupling coupling_;
  const Scenario* scenario_;
};

}  // namespace platoon
