#include "platoon/simulation/platoon_rhs.h"

#include <algorithm>
#include <type_traits>

namespace platoon {
namespace {

// eps_i = -gx_i (Lx z)_i - gv_i (Lv v)_i for a row with both neighbours, distributed over the
// neighbours as the interior loop computes it (so boundary and interior rows round alike).
inline double Eps(const CouplingRow& r, double zl, double zc, double zr, double vl, double vc,
                  double vr) {
  return (r.gx * r.x.left) * zl - (r.gx * r.x.diag) * zc + (r.gx * r.x.right) * zr +
         (r.gv * r.v.left) * vl - (r.gv * r.v.diag) * vc + (r.gv * r.v.right) * vr;
}

// The same for the path's tail row, which has no right neighbour.
inline double TailEps(const CouplingRow& r, double zl, double zc, double vl, double vc) {
  return r.gx * (r.x.left * zl - r.x.diag * zc) + r.gv * (r.v.left * vl - r.v.diag * vc);
}

// Rows first..last of the coupling block; inlined into each clone of Evaluate with its own
// restrict-qualified copies of the pointers, so the loop vectorizes without alias checks.
template <class Rows>
[[gnu::always_inline]] inline void Interior(const Rows& rows, std::int64_t first, std::int64_t last,
                                            bool third, const double* __restrict z,
                                            const double* __restrict v, const double* __restrict w,
                                            double* __restrict out) {
  if constexpr (std::is_same_v<Rows, Coupling::UniformRows>) {
    // Identical vehicles: the row's products are loop constants, kept in registers.
    const CouplingRow& r = rows.row;
    const double xl = r.gx * r.x.left, xd = r.gx * r.x.diag, xr = r.gx * r.x.right;
    const double vl = r.gv * r.v.left, vd = r.gv * r.v.diag, vr = r.gv * r.v.right;
    const double a = r.friction;
    if (third) {
      for (std::int64_t i = first; i <= last; ++i) {
        out[i] = xl * z[i - 1] - xd * z[i] + xr * z[i + 1] + vl * v[i - 1] - vd * v[i] +
                 vr * v[i + 1] - a * w[i];
      }
    } else {
      for (std::int64_t i = first; i <= last; ++i) {
        out[i] =
            xl * z[i - 1] - xd * z[i] + xr * z[i + 1] + vl * v[i - 1] - vd * v[i] + vr * v[i + 1];
      }
    }
    return;
  } else if constexpr (requires { rows.gx; }) {
    // Per-vehicle gains (and friction) with shared asymmetries: two (three) streams, and the
    // products of Eps formed here, with the same roundings as the coupling's stored ones.
    const CouplingRow& r = rows.row;
    const double xl = r.x.left, xd = r.x.diag, xr = r.x.right;
    const double vl = r.v.left, vd = r.v.diag, vr = r.v.right;
    const double* __restrict gx = rows.gx;
    const double* __restrict gv = rows.gv;
    constexpr bool kFriction = std::is_same_v<Rows, Coupling::GainRows<true>>;
    const double* __restrict a = rows.friction;
    const double a0 = r.friction;
    if (third) {
      for (std::int64_t i = first; i <= last; ++i) {
        out[i] = (gx[i] * xl) * z[i - 1] - (gx[i] * xd) * z[i] + (gx[i] * xr) * z[i + 1] +
                 (gv[i] * vl) * v[i - 1] - (gv[i] * vd) * v[i] + (gv[i] * vr) * v[i + 1] -
                 (kFriction ? a[i] : a0) * w[i];
      }
    } else {
      for (std::int64_t i = first; i <= last; ++i) {
        out[i] = (gx[i] * xl) * z[i - 1] - (gx[i] * xd) * z[i] + (gx[i] * xr) * z[i + 1] +
                 (gv[i] * vl) * v[i - 1] - (gv[i] * vd) * v[i] + (gv[i] * vr) * v[i + 1];
      }
    }
  } else {
    // Every field per vehicle: five streams (gx_i, gv_i, rho_x_i, rho_v_i, a_i). The weights
    // 1 - rho_i are formed here as LaplacianRow forms them, so the rows round as the stored ones.
    const Coupling::ArrayRows::Streams k = rows.streams();
    const double* __restrict gx = k.gx;
    const double* __restrict gv = k.gv;
    const double* __restrict rx = k.rho_x;
    const double* __restrict rv = k.rho_v;
    const double* __restrict a = k.friction;
    const double d = k.diag;
    if (third) {
      for (std::int64_t i = first; i <= last; ++i) {
        out[i] = (gx[i] * (1.0 - rx[i])) * z[i - 1] - (gx[i] * d) * z[i] +
                 (gx[i] * rx[i]) * z[i + 1] + (gv[i] * (1.0 - rv[i])) * v[i - 1] -
                 (gv[i] * d) * v[i] + (gv[i] * rv[i]) * v[i + 1] - a[i] * w[i];
      }
    } else {
      for (std::int64_t i = first; i <= last; ++i) {
        out[i] = (gx[i] * (1.0 - rx[i])) * z[i - 1] - (gx[i] * d) * z[i] +
                 (gx[i] * rx[i]) * z[i + 1] + (gv[i] * (1.0 - rv[i])) * v[i - 1] -
                 (gv[i] * d) * v[i] + (gv[i] * rv[i]) * v[i + 1];
      }
    }
  }
}

}  // namespace

PlatoonRhs::PlatoonRhs(const PlatoonParams& params, const Scenario& scenario)
    : params_(params), coupling_(params), scenario_(&scenario) {
  if (!params_.paper_member()) {
    family_.emplace(params_);
    family_->CacheRows();  // read at every evaluation
  }
}

// AVX2 and baseline clones chosen at load time. Neither enables FMA, so both clones round
// identically and results do not depend on the CPU. Clang (the fuzz build) would need the
// attribute on the header's first declaration; it builds the baseline alone.
#if defined(__clang__)
#define PLATOON_RHS_CLONES
#else
#define PLATOON_RHS_CLONES __attribute__((target_clones("avx2", "default")))
#endif
PLATOON_RHS_CLONES void PlatoonRhs::EvaluateRows(const double* __restrict y,
                                                 double* __restrict dydt, double t,
                                                 std::int64_t first, std::int64_t last) const {
  const std::int64_t n = params_.n;
  const std::int64_t m = n + 1;
  const bool third = params_.order == 3;
  if (family_) {
    const LeaderState leader = scenario_->Leader(t);
    family_->Evaluate(y, dydt, {leader.z, leader.v, leader.a});
    dydt[0] = leader.v;
    dydt[m] = leader.a;
    if (third) dydt[2 * m] = 0.0;
    if (params_.feedforward) dydt[3 * m] = 0.0;
    return;
  }
  const double* __restrict z = y;
  const double* __restrict v = y + m;
  const double* __restrict w = y + 2 * m;  // z'' (order 3 only)
  double* __restrict dz = dydt;
  double* dv = dydt + m;  // may alias `out` for order 2
  // The block that receives the coupling: z''' for order 3, z'' for order 2.
  double* __restrict out = dydt + (params_.order - 1) * m;
  const Coupling& c = coupling_;
  const auto in_rows = [&](std::int64_t i) { return i >= first && i <= last; };

  std::copy(v + first, v + last + 1, dz + first);
  if (third) std::copy(w + first, w + last + 1, dv + first);
  const auto finish = [&](std::int64_t i, const CouplingRow& r, double eps) {
    out[i] = third ? eps - r.friction * w[i] : eps;
  };

  double z0 = z[0], v0 = v[0];
  if (!c.ring()) {
    const LeaderState leader = scenario_->Leader(t);
    z0 = leader.z;
    v0 = leader.v;
    if (first == 0) {
      dz[0] = leader.v;
      if (third) {
        dv[0] = leader.a;
        out[0] = 0.0;
      } else {
        out[0] = leader.a;
      }
    }
    // Row 1 reads the leader from the scenario, not from the state.
    if (n >= 2 && in_rows(1)) {
      const CouplingRow r1 = c.interior_row(1);
      finish(1, r1, Eps(r1, z0, z[1], z[2], v0, v[1], v[2]));
    }
  }
  for (const Coupling::Neighbours& b : c.BoundaryRows()) {
    if (!in_rows(b.i)) continue;
    const CouplingRow& r = b.row;
    const double zl = !c.ring() && b.left == 0 ? z0 : z[b.left];
    const double vl = !c.ring() && b.left == 0 ? v0 : v[b.left];
    finish(b.i, r,
           b.right < 0 ? TailEps(r, zl, z[b.i], vl, v[b.i])
                       : Eps(r, zl, z[b.i], z[b.right], vl, v[b.i], v[b.right]));
  }

  // Interior rows (ring 1..N-1; path 2..N-1, row 1 reads the leader above): the hot loop,
  // branch-free and vectorizable.
  const std::int64_t lo = std::max<std::int64_t>(first, c.ring() ? 1 : 2);
  const std::int64_t hi = std::min<std::int64_t>(last, n - 1);
  if (lo <= hi) {
    c.ForInterior(
        lo,
        hi, [&](std::int64_t a, std::int64_t b, const auto& rows) __attribute__((always_inline)) {
          Interior(rows, a, b, third, z, v, w, out);
        });
  }
  // Leader coupling: the z_0 term of every follower row, W (gx_i z_0 + gv_i z_0'), after all
  // rows are written.
  if (c.leader_coupling() != 0.0) {
    const auto add_leader = [&](std::int64_t i, const CouplingRow& r) {
      out[i] += (r.gx * r.x.leader) * z0 + (r.gv * r.v.leader) * v0;
    };
    // The stored rows, not row(i), which rebuilds each one on this hot path.
    for (std::int64_t i = std::max<std::int64_t>(first, 1); i <= std::min(last, n - 1); ++i) {
      add_leader(i, c.interior_row(i));
    }
    for (const Coupling::Neighbours& b : c.BoundaryRows()) {
      if (in_rows(b.i)) add_leader(b.i, b.row);
    }
  }
  const double segment = segment_ >= 0 ? segment_ : t;
  for (const Disturbance& d : scenario_->disturbances) {
    if (in_rows(d.vehicle)) out[d.vehicle] += d.Forcing(params_.order, t, segment);
  }
}

}  // namespace platoon
