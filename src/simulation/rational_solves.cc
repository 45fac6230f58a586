// The rational method's banded solves with I - s M (rational_error_dynamics.h): the factors of
// T(s), the plain solve, the path's solve fused with the stepper's accumulation, and that
// accumulation on its own.

#include <algorithm>
#include <cstdint>
#include <stdexcept>

#include "rational_error_dynamics.h"

namespace platoon::rational_detail {

void ErrorDynamics::Factor(double s, std::int64_t lo, std::int64_t hi) {
  s_ = s;
  lo_ = lo;
  hi_ = hi;
  const double beta = third_ ? s * s * s : s * s, delta = third_ ? s * s : s;
  const bool third = third_;
  rows_.Resize(hi - lo + 1);
  coupling().AssembleRows(
      lo, hi,
      [&](const CouplingRow& r) {
        return Coupling::RowTerms{third ? 1.0 + s * r.friction : 1.0, beta * r.gx, delta * r.gv};
      },
      rows_.sub.data(), rows_.diag.data(), rows_.sup.data());
  const bool ok =
      ring_ ? ring_lu_.Factor(rows_.sub.data(), rows_.diag.data(), rows_.sup.data(), m_)
            : path_lu_.Factor(rows_.sub.data(), rows_.diag.data(), rows_.sup.data(), hi - lo + 1);
  // The solvers cannot fail on these matrices (RationalIntegratorApplies guarantees the
  // non-negative couplings); a failure is a broken invariant.
  if (!ok) throw std::logic_error("rational integrator: a tridiagonal pivot vanished");
}

// The blocks of a solve's right-hand side r = (r1, r2[, r3]) and solution x, and row i of
// the reduced right-hand side that T(s) solves for:
//   order 3: r3 - s Gx Lx (r1 + s r2) - s Gv Lv r2,   order 2: r2 - s Gx Lx r1,
// with the row's neighbours il and ir (Tail: the path's last row, no right neighbour). Formed
// here rather than with PlatoonRhs: one pass over r, no temporaries, on the hottest loop of
// the method; Solve() and SolvePath() share it, so they round alike.
struct ErrorDynamics::Blocks {
  const double* __restrict r1;
  const double* __restrict r2;
  const double* __restrict r3;
  double* __restrict x1;
  double* __restrict x2;
  double* __restrict out;  // the block T(s) solves for: x3 (order 3) or x2 (order 2)
  double s;
  double q(std::int64_t k) const { return r1[k] + s * r2[k]; }
  template <bool kThird>
  [[gnu::always_inline]] double Row(const CouplingRow& c, std::int64_t i, std::int64_t il,
                                    std::int64_t ir) const {
    const double sgx = s * c.gx, sgv = s * c.gv;
    if constexpr (kThird) {
      return r3[i] - sgx * (c.x.diag * q(i) - c.x.left * q(il) - c.x.right * q(ir)) -
             sgv * (c.v.diag * r2[i] - c.v.left * r2[il] - c.v.right * r2[ir]);
    } else {
      return r2[i] - sgx * (c.x.diag * r1[i] - c.x.left * r1[il] - c.x.right * r1[ir]);
    }
  }
  template <bool kThird>
  [[gnu::always_inline]] double Tail(const CouplingRow& c, std::int64_t i, std::int64_t il) const {
    const double sgx = s * c.gx, sgv = s * c.gv;
    if constexpr (kThird) {
      return r3[i] - sgx * (c.x.diag * q(i) - c.x.left * q(il)) -
             sgv * (c.v.diag * r2[i] - c.v.left * r2[il]);
    } else {
      return r2[i] - sgx * (c.x.diag * r1[i] - c.x.left * r1[il]);
    }
  }
  double Boundary(bool third, const Coupling::Neighbours& b) const {
    if (b.right < 0)
      return third ? Tail<true>(b.row, b.i, b.left) : Tail<false>(b.row, b.i, b.left);
    return third ? Row<true>(b.row, b.i, b.left, b.right) : Row<false>(b.row, b.i, b.left, b.right);
  }
};

ErrorDynamics::Blocks ErrorDynamics::SolveBlocks(const double* r, double* x) const {
  const std::int64_t m = m_;
  return {r, r + m, r + 2 * m, x, x + m, third_ ? x + 2 * m : x + m, s_};
}

void ErrorDynamics::Solve(const double* __restrict r, double* __restrict x, Clock c) const {
  const std::int64_t n = n_, lo = lo_, hi = hi_;
  const double s = s_;
  const bool third = third_;
  const Blocks k = SolveBlocks(r, x);
  const double* __restrict r1 = k.r1;
  const double* __restrict r2 = k.r2;
  double* __restrict x1 = k.x1;
  double* __restrict x2 = k.x2;
  double* __restrict out = k.out;
  const std::int64_t first = std::max<std::int64_t>(lo, 1), last = std::min(hi, n - 1);
  if (first <= last) {
    coupling().ForInterior(first, last, [&](std::int64_t a, std::int64_t b, const auto& rows) {
      if (third) {
        for (std::int64_t i = a; i <= b; ++i) out[i] = k.Row<true>(rows(i), i, i - 1, i + 1);
      } else {
        for (std::int64_t i = a; i <= b; ++i) out[i] = k.Row<false>(rows(i), i, i - 1, i + 1);
      }
    });
  }
  for (const Coupling::Neighbours& b : coupling().BoundaryRows()) {
    if (b.i >= lo && b.i <= hi) out[b.i] = k.Boundary(third, b);
  }
  if (ring_) {
    AddForces(out, lo, hi, s);
    ring_lu_.Solve(out);
  } else {
    if (errors_) {
      AddForcing(out, lo, hi, s, c.a);
      const double top = c.Block(top_block());
      out[lo] -= cut_below() * top;
      out[hi] -= cut_above() * top;
    } else {
      AddDrive(out, lo, hi, s, c);
    }
    AddForces(out, lo, hi, s);
    path_lu_.Solve(out + lo);
  }
  if (third) {
    for (std::int64_t i = lo; i <= hi; ++i) x2[i] = r2[i] + s * out[i];
  }
  for (std::int64_t i = lo; i <= hi; ++i) x1[i] = r1[i] + s * x2[i];
  SetGhosts(x, lo, hi, c);
}

void ErrorDynamics::SolvePath(const double* __restrict r, double* __restrict x, Clock c, double cj,
                              double bj, double* __restrict next,
                              double* __restrict estimate) const {
  const std::int64_t m = m_, n = n_, lo = lo_, hi = hi_;
  const double s = s_;
  const bool third = third_;
  const Blocks k = SolveBlocks(r, x);
  const double* __restrict r1 = k.r1;
  const double* __restrict r2 = k.r2;
  double* __restrict x1 = k.x1;
  double* __restrict x2 = k.x2;
  const Coupling::Neighbours* tail = nullptr;
  for (const Coupling::Neighbours& b : coupling().BoundaryRows()) tail = &b;  // row N
  const bool errors = errors_;
  const double a0 = c.a, top = c.Block(top_block());
  const double below = cut_below() * top, above = cut_above() * top;
  const bool drive = c.z != 0.0 || c.v != 0.0;
  const auto back = [&](std::int64_t j, double y) __attribute__((always_inline)) {
    const std::int64_t i = lo + j;
    if (third) {
      x2[i] = r2[i] + s * y;
      x1[i] = r1[i] + s * x2[i];
      if (next != nullptr) {
        next[i] += cj * x1[i];
        next[m + i] += cj * x2[i];
        next[2 * m + i] += cj * y;
      }
      estimate[i] += bj * x1[i];
      estimate[m + i] += bj * x2[i];
      estimate[2 * m + i] += bj * y;
    } else {
      x1[i] = r1[i] + s * y;
      if (next != nullptr) {
        next[i] += cj * x1[i];
        next[m + i] += cj * y;
      }
      estimate[i] += bj * x1[i];
      estimate[m + i] += bj * y;
    }
  };
  // AddForcing's term and the ghosts' terms of Solve(), or AddDrive's, then AddForces', in
  // its order.
  const double* __restrict force = forces();
  const double fsign = force_sign();
  const auto finish = [&](double value, std::int64_t i, const CouplingRow& row)
      __attribute__((always_inline)) {
    if (!errors) {
      if (drive && i == 1) {
        value += s * ((row.gx * row.x.left) * c.z + (row.gv * row.v.left) * c.v);
      }
    } else {
      if (a0 != 0.0) value += s * (third ? row.friction * a0 : a0);
      if (i == lo) value -= below;
      if (i == hi) value -= above;
    }
    if (force != nullptr) value += s * (fsign * force[i]);
    return value;
  };
  const std::int64_t last = std::min(hi, n - 1);
  coupling().ForInterior(
      std::max<std::int64_t>(lo, 1), std::max(last, lo),
      [&](std::int64_t, std::int64_t, const auto& rows) __attribute__((always_inline)) {
        const auto rhs = [&](std::int64_t j) __attribute__((always_inline)) {
          const std::int64_t i = lo + j;
          if (i > last) {  // the tail row N
            const CouplingRow& t = tail->row;
            return finish(third ? k.Tail<true>(t, i, i - 1) : k.Tail<false>(t, i, i - 1), i, t);
          }
          const CouplingRow row = rows(i);
          return finish(
              third ? k.Row<true>(row, i, i - 1, i + 1) : k.Row<false>(row, i, i - 1, i + 1), i,
              row);
        };
        path_lu_.SolveFused(k.out + lo, rhs, back);
      });
  SetGhosts(x, lo, hi, c);
}

void Accumulate(const ActiveWindow& window, std::int64_t m, int blocks, const double* __restrict u,
                double c, double b, double* __restrict next, double* __restrict estimate) {
  for (int blk = 0; blk < blocks; ++blk) {
    for (const VehicleRange& r : window.ranges()) {
      const std::int64_t first = blk * m + r.first, last = blk * m + r.last;
      if (next == nullptr) {
        for (std::int64_t k = first; k <= last; ++k) estimate[k] += b * u[k];
      } else {
        for (std::int64_t k = first; k <= last; ++k) {
          next[k] += c * u[k];
          estimate[k] += b * u[k];
        }
      }
    }
  }
}

}  // namespace platoon::rational_detail
