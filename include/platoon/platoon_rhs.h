#pragma once
// The right-hand side y' = M y of eq. overallSystemPath / eq. overallSystemCircle, applied in
// O(N) from the tridiagonal structure of the Laplacians; no matrix is assembled.

#include <cstdint>
#include <vector>

#include "platoon/platoon_params.h"
#include "platoon/scenario.h"

namespace platoon {

class PlatoonRhs {
 public:
  // `scenario` supplies the driven leader of the path topology and must outlive this object;
  // it is ignored for the circular topology, where vehicle 0 is a ring member.
  PlatoonRhs(const PlatoonParams& params, const Scenario& scenario);

  // Order 3, for each follower i (and every vehicle of the ring):
  //   z_i''' = -a z_i'' - gx (Lx z)_i - gv (Lv z')_i
  // with (L z)_i = z_i - (1 - rho) z_{i-1} - rho z_{i+1} inside the platoon, z_N - z_{N-1} at
  // the path's tail (regular boundary condition) and wrap-around indices on the ring.
  // Order 2: z_i'' = -gx (Lx z)_i - gv (Lv z')_i. The path leader's z_0, z_0' are taken from
  // the scenario at time t, so the leader is exact whatever the integrator does.
  void Evaluate(const double* y, double* dydt, double t) const;

  void operator()(const std::vector<double>& y, std::vector<double>& dydt, double t) const {
    Evaluate(y.data(), dydt.data(), t);
  }

  const PlatoonParams& params() const { return params_; }

 private:
  PlatoonParams params_;
  const Scenario* scenario_;
  // Coefficients of eps_i = cxl z_{i-1} - gx z_i + cxr z_{i+1} + (same for v).
  double cxl_, cxr_, cvl_, cvr_;
};

}  // namespace platoon
