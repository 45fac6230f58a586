#include "platoon/platoon_rhs.h"

#include <algorithm>

namespace platoon {

PlatoonRhs::PlatoonRhs(const PlatoonParams& params, const Scenario& scenario)
    : params_(params),
      scenario_(&scenario),
      cxl_(params.gx * (1.0 - params.rho_x)),
      cxr_(params.gx * params.rho_x),
      cvl_(params.gv * (1.0 - params.rho_v)),
      cvr_(params.gv * params.rho_v) {
  params_.Validate();
}

// AVX2 and baseline clones chosen at load time. Neither enables FMA, so both clones round
// identically and results do not depend on the CPU.
__attribute__((target_clones("avx2", "default"))) void PlatoonRhs::Evaluate(
    const double* __restrict y, double* __restrict dydt, double t) const {
  const std::int64_t n = params_.n;
  const std::int64_t m = n + 1;
  const bool third = params_.order == 3;
  const double* __restrict z = y;
  const double* __restrict v = y + m;
  const double* __restrict w = y + 2 * m;  // z'' (order 3 only)
  double* __restrict dz = dydt;
  double* dv = dydt + m;  // may alias `out` for order 2
  // The block that receives the coupling: z''' for order 3, z'' for order 2.
  double* __restrict out = dydt + (params_.order - 1) * m;
  const double a = params_.friction;
  const double gx = params_.gx;
  const double gv = params_.gv;
  const double cxl = cxl_, cxr = cxr_, cvl = cvl_, cvr = cvr_;

  std::copy(v, v + m, dz);
  if (third) std::copy(w, w + m, dv);

  // eps_i from explicit neighbour values, for the rows that touch a boundary.
  const auto eps = [&](double zl, double zc, double zr, double vl, double vc, double vr) {
    return cxl * zl - gx * zc + cxr * zr + cvl * vl - gv * vc + cvr * vr;
  };

  double z0, v0;
  if (params_.topology == Topology::kPath) {
    const LeaderState leader = scenario_->Leader(t);
    z0 = leader.z;
    v0 = leader.v;
    dz[0] = leader.v;
    if (third) {
      dv[0] = leader.a;
      out[0] = 0.0;
    } else {
      out[0] = leader.a;
    }
    // Tail: eps_N = gx (z_{N-1} - z_N) + gv (v_{N-1} - v_N).
    const double zp = n == 1 ? z0 : z[n - 1];
    const double vp = n == 1 ? v0 : v[n - 1];
    const double tail = gx * (zp - z[n]) + gv * (vp - v[n]);
    out[n] = third ? tail - a * w[n] : tail;
    if (n >= 2) {
      const double e1 = eps(z0, z[1], z[2], v0, v[1], v[2]);
      out[1] = third ? e1 - a * w[1] : e1;
    }
  } else {
    const double e0 = eps(z[n], z[0], z[1], v[n], v[0], v[1]);
    const double en = eps(z[n - 1], z[n], z[0], v[n - 1], v[n], v[0]);
    out[0] = third ? e0 - a * w[0] : e0;
    out[n] = third ? en - a * w[n] : en;
    if (n >= 2) {
      const double e1 = eps(z[0], z[1], z[2], v[0], v[1], v[2]);
      out[1] = third ? e1 - a * w[1] : e1;
    }
  }

  // Interior rows 2..N-1: the hot loop, branch-free and vectorizable.
  if (third) {
    for (std::int64_t i = 2; i < n; ++i) {
      out[i] = cxl * z[i - 1] - gx * z[i] + cxr * z[i + 1] + cvl * v[i - 1] - gv * v[i] +
               cvr * v[i + 1] - a * w[i];
    }
  } else {
    for (std::int64_t i = 2; i < n; ++i) {
      out[i] =
          cxl * z[i - 1] - gx * z[i] + cxr * z[i + 1] + cvl * v[i - 1] - gv * v[i] + cvr * v[i + 1];
    }
  }
}

}  // namespace platoon
