#include "platoon/simulation/rational_integrator.h"

#include <fmt/format.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "platoon/common/validation.h"
#include "platoon/common/zero_buffer.h"
#include "platoon/linalg/tridiagonal.h"
#include "platoon/model/coupling.h"
#include "platoon/model/symbol.h"
#include "platoon/simulation/active_window.h"
#include "platoon/simulation/platoon_rhs.h"
#include "platoon/simulation/stepper.h"

namespace platoon {
namespace {

using State = std::vector<double>;
constexpr int kPoles = RationalMethod::kPoles;

// L_n(x) and L_n'(x) by the three-term recurrence (k+1) L_{k+1} = (2k+1-x) L_k - k L_{k-1}
// and x L_n' = n (L_n - L_{n-1}).
std::pair<long double, long double> Laguerre(int n, long double x) {
  long double prev = 1.0L, cur = 1.0L - x;
  for (int k = 1; k < n; ++k) {
    const long double next = ((2 * k + 1 - x) * cur - k * prev) / (k + 1);
    prev = cur;
    cur = next;
  }
  return {cur, n * (cur - prev) / x};
}

long double Binomial(int n, int k) {
  long double r = 1.0L;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

long double Factorial(int n) {
  long double r = 1.0L;
  for (int i = 2; i <= n; ++i) r *= i;
  return r;
}

// Order conditions: with w = 1/(1 - gamma z) = sum_k gamma^k z^k, w^j has the Taylor
// coefficients binom(j+k-1, k) gamma^k, so R(z) = e^z + O(z^6) is the 6x6 linear system
// sum_j c_j binom(j+k-1, k) gamma^k = 1/k!, k = 0..5; gamma = 1/x_3 also cancels z^6.
RationalMethod Derive() {
  RationalMethod method;
  long double x = 3.0L;  // the third root of L_6 is 2.9927...
  for (int it = 0; it < 100; ++it) {
    const auto [value, slope] = Laguerre(kPoles, x);
    const long double dx = value / slope;
    x -= dx;
    if (std::abs(dx) < 1e-18L * x) break;
  }
  const long double gamma = 1.0L / x;
  using Matrix = Eigen::Matrix<long double, kPoles, kPoles>;
  using Vector = Eigen::Matrix<long double, kPoles, 1>;
  Matrix a;
  Vector rhs;
  for (int k = 0; k < kPoles; ++k) {
    for (int j = 1; j <= kPoles; ++j) a(k, j - 1) = Binomial(j + k - 1, k) * std::pow(gamma, k);
    rhs(k) = 1.0L / Factorial(k);
  }
  const Vector c = a.partialPivLu().solve(rhs);
  long double c7 = -1.0L / Factorial(kPoles + 1);
  for (int j = 1; j <= kPoles; ++j) {
    c7 += c(j - 1) * Binomial(j + kPoles, kPoles + 1) * std::pow(gamma, kPoles + 1);
  }
  method.gamma = static_cast<double>(gamma);
  for (int j = 0; j < kPoles; ++j) method.c[j] = static_cast<double>(c(j));
  method.error_constant = static_cast<double>(c7);
  return method;
}

// The leader's state (z_0, z_0', z_0'') in the path's relative frame: while its acceleration
// is constant it obeys C' = A C with A nilpotent (z' = v, v' = a, a' = 0), and drives row 1 of
// the platoon (every row under leader coupling) through the leader column B of the
// Laplacians. The augmented system (x, C)' = [[M, B], [0, A]] (x, C) is linear and
// homogeneous, so the rational method applies to it unchanged; its solves with I - s A are
// two multiply-adds.
struct Clock {
  double z = 0.0, v = 0.0, a = 0.0;
  Clock Solve(double s) const {  // (I - s A)^{-1} C
    const double v_new = v + s * a;
    return {z + s * v_new, v_new, a};
  }
  double Block(int b) const { return b == 0 ? z : b == 1 ? v : a; }
};

// The linear dynamics u' = M u (+ B C on the path) that the rational method integrates, and
// the solves with I - s M, all from the rows of the model's Coupling, on the rows lo..hi of
// an active window. Path: u = (e, e'[, e'']) are the spacing errors e_i = z_0 - z_i in blocks
// of N+1 whose entry 0 (the leader) is identically zero, driven by the leader's clock C
// through the uniform term a_i z_0'' of e''' (order 3; z_0'' of e'', order 2). Every vehicle
// the motion has not reached has u = C exactly (its errors are the leader's relative motion:
// U(C) solves every row away from the leader since Lx 1 = 0), so beyond the window each
// buffer holds the far value of its quantity in one ghost entry on each side (lo - 1 when
// lo > 1, hi + 1 when hi < N), which the rows at the window's edges read; beyond the ghosts
// nothing is read. Ring: the deviations of all N+1 members from their mean motion, on the
// whole ring.
class ErrorDynamics {
 public:
  explicit ErrorDynamics(const PlatoonParams& params)
      : n_(params.n),
        m_(params.vehicles()),
        third_(params.order == 3),
        ring_(params.topology == Topology::kCircular),
        rest_(RestingLeader()),
        rhs_(params, rest_) {}

  std::int64_t vehicles() const { return m_; }
  const Coupling& coupling() const { return rhs_.coupling(); }
  int top_block() const { return third_ ? 2 : 1; }  // the block that the coupling drives

  // f = M u + B C (+ E d when `forced`) on rows lo..hi: PlatoonRhs with a leader at rest,
  // plus the leader's acceleration term (and the disturbances' forces, SetForces).
  void Apply(const double* u, double* f, std::int64_t lo, std::int64_t hi, Clock c,
             bool forced) const {
    rhs_.EvaluateRows(u, f, 0.0, lo, hi);
    if (forced) AddForces(f + top_block() * m_, lo, hi, 1.0);
    if (ring_) return;
    if (errors_) {
      AddForcing(f + top_block() * m_, lo, hi, 1.0, c.a);
    } else {
      AddDrive(f + top_block() * m_, lo, hi, 1.0, c);
    }
  }

  // The frame of the path's state: the spacing errors u (true), or the state relative to the
  // far field x = y - F (false), in which the leader drives row 1 through the leader column
  // B of Lx and Lv (B C = gx_1 left_1 z_0 + gv_1 left_1 z_0') and every vehicle the motion has
  // not reached is exactly zero (so the ghosts are zero too). Leader coupling, which makes
  // every row a leader's neighbour, is only integrated in the error frame.
  void SetErrorFrame(bool errors) { errors_ = errors; }
  bool error_frame() const { return errors_; }

  // out_1 += scale (B C) (relative frame).
  void AddDrive(double* out, std::int64_t lo, std::int64_t hi, double scale, Clock c) const {
    if ((c.z == 0.0 && c.v == 0.0) || lo > 1 || hi < 1) return;
    const CouplingRow r = coupling().row(1);
    out[1] += scale * ((r.gx * r.x.left) * c.z + (r.gv * r.v.left) * c.v);
  }

  // out_i += scale a_i a0 (order 3; scale a0 for order 2) on rows lo..hi.
  void AddForcing(double* out, std::int64_t lo, std::int64_t hi, double scale, double a0) const {
    if (a0 == 0.0) return;
    if (!third_) {
      for (std::int64_t i = lo; i <= hi; ++i) out[i] += scale * a0;
      return;
    }
    const Coupling& k = coupling();
    for (std::int64_t i = std::max<std::int64_t>(lo, 1); i <= std::min(hi, n_ - 1); ++i) {
      out[i] += scale * (k.interior_row(i).friction * a0);
    }
    for (const Coupling::Neighbours& b : k.BoundaryRows()) {
      if (b.i >= lo && b.i <= hi) out[b.i] += scale * (b.row.friction * a0);
    }
  }

  // The disturbances' forces on the top block on a segment that starts at t, as states of
  // the augmented system (u, C, d, q)': a step or pulse of order 2 is a constant d (d' = 0);
  // a sine is an oscillator q = (S, K) = (sin, cos)(W (t - T0)), q' = Omega q with
  // Omega = [[0, W], [-W, 0]], whose force is A S (order 2, A sin) or A W K (order 3, d' of
  // A sin). Like the clock, each solve takes the states' next power ((I - s Omega)^-1 q for
  // the oscillators, NextForces) and adds s E d to its right-hand side; E d is +d_j in the
  // relative frame and on the ring, -d_j in the error frame (e = z_0 - z). The error estimate
  // then covers the oscillators' rational approximation too; each step starts from their
  // exact phase (ForcesAt). Steps and pulses of order 3 are jumps of z'' instead
  // (RationalStepper::Jump).
  void SetForces(const Scenario& scenario, double t) {
    for (const std::int64_t j : forced_) force_[static_cast<std::size_t>(j)] = 0.0;
    forced_.clear();
    constants_.clear();
    sines_.clear();
    for (const Disturbance& d : scenario.disturbances) {
      if (!d.Active(t)) continue;
      if (d.kind == DisturbanceKind::kSine) {
        sines_.push_back({d.vehicle, third_ ? d.amplitude * d.p : d.amplitude, d.p, d.t0});
      } else if (!third_) {
        constants_.push_back({d.vehicle, d.amplitude});
      } else {
        continue;
      }
      if (force_.size() == 0) force_.Reset(static_cast<std::size_t>(m_));
      if (std::find(forced_.begin(), forced_.end(), d.vehicle) == forced_.end()) {
        forced_.push_back(d.vehicle);
      }
    }
    phase_.resize(sines_.size());
    ForcesAt(t);
  }
  // The forces at t, from the oscillators' exact phase (the powers of a step start here).
  void ForcesAt(double t) {
    if (forced_.empty()) return;
    for (std::size_t k = 0; k < sines_.size(); ++k) {
      const double angle = sines_[k].omega * (t - sines_[k].t0);
      phase_[k] = {std::sin(angle), std::cos(angle)};
    }
    WriteForces();
  }
  // The next power of the oscillators, (I - s Omega)^-1 q, and the forces from it.
  void NextForces(double s) {
    if (sines_.empty()) return;
    for (std::size_t k = 0; k < sines_.size(); ++k) {
      const double sw = s * sines_[k].omega, scale = 1.0 / (1.0 + sw * sw);
      const auto [sine, cosine] = phase_[k];
      phase_[k] = {(sine + sw * cosine) * scale, (cosine - sw * sine) * scale};
    }
    WriteForces();
  }
  // out_i += scale d_i'(t) on rows lo..hi: the forces' rates (the constants' are zero), for
  // u'' = M u' + B C' + E d' of the dense output.
  void AddForceRates(double* out, std::int64_t lo, std::int64_t hi, double scale,
                     double t) const {
    const double sign = force_sign();
    for (const Sine& q : sines_) {
      if (q.vehicle < lo || q.vehicle > hi) continue;
      const double angle = q.omega * (t - q.t0);
      const double rate = third_ ? -q.coefficient * q.omega * std::sin(angle)
                                 : q.coefficient * q.omega * std::cos(angle);
      out[q.vehicle] += scale * (sign * rate);
    }
  }
  // The forces per vehicle in the current frame's sign (nullptr: none this segment), and
  // out_i += scale (E d)_i on rows lo..hi, every row alike, as the fused solve adds them.
  const double* forces() const { return forced_.empty() ? nullptr : force_.data(); }
  double force_sign() const { return !ring_ && errors_ ? -1.0 : 1.0; }
  void AddForces(double* out, std::int64_t lo, std::int64_t hi, double scale) const {
    const double* d = forces();
    if (d == nullptr) return;
    const double sign = force_sign();
    for (std::int64_t i = lo; i <= hi; ++i) out[i] += scale * (sign * d[i]);
  }

  // Writes the far value c (block by block) into the ghost entries of the window lo..hi.
  void SetGhosts(double* u, std::int64_t lo, std::int64_t hi, Clock c) const {
    if (ring_ || !errors_) return;
    const int blocks = third_ ? 3 : 2;
    for (int b = 0; b < blocks; ++b) {
      if (lo > 1) u[b * m_ + lo - 1] = c.Block(b);
      if (hi < n_) u[b * m_ + hi + 1] = c.Block(b);
    }
  }

  // Factors T(s) = diag(alpha_i) + beta Gx Lx + delta Gv Lv on rows lo..hi (path; the whole
  // ring): order 3 has (alpha_i, beta, delta) = (1 + s a_i, s^3, s^2), order 2 (1, s^2, s).
  // With non-negative gains and frictions T(s) is strictly diagonally dominant by rows (Lx, Lv
  // have zero row sums), so Thomas' algorithm needs no pivoting.
  void Factor(double s, std::int64_t lo, std::int64_t hi) {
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
  // T's entries that couple the window's first and last row to the ghosts beyond them
  // (T_{lo,lo-1}, T_{hi,hi+1}; 0 where the window reaches the platoon's end).
  double cut_below() const { return !ring_ && lo_ > 1 ? rows_.sub.front() : 0.0; }
  double cut_above() const { return !ring_ && hi_ < n_ ? rows_.sup.back() : 0.0; }

  // The blocks of a solve's right-hand side r = (r1, r2[, r3]) and solution x, and row i of
  // the reduced right-hand side that T(s) solves for:
  //   order 3: r3 - s Gx Lx (r1 + s r2) - s Gv Lv r2,   order 2: r2 - s Gx Lx r1,
  // with the row's neighbours il and ir (Tail: the path's last row, no right neighbour). Formed
  // here rather than with PlatoonRhs: one pass over r, no temporaries, on the hottest loop of
  // the method; Solve() and SolvePath() share it, so they round alike.
  struct Blocks {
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
    [[gnu::always_inline]] double Tail(const CouplingRow& c, std::int64_t i,
                                       std::int64_t il) const {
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
      return third ? Row<true>(b.row, b.i, b.left, b.right)
                   : Row<false>(b.row, b.i, b.left, b.right);
    }
  };
  Blocks SolveBlocks(const double* r, double* x) const {
    const std::int64_t m = m_;
    return {r, r + m, r + 2 * m, x, x + m, third_ ? x + 2 * m : x + m, s_};
  }

  // u = (I - s M)^{-1} (r + s B C) on the factored rows, with s and the rows from the last
  // Factor(); r's ghosts hold its far value, and u's are set to c (the clock's power, the far
  // value of u). Order 3: with r = (r1, r2, r3) the last block solves
  //   T(s) x3 = r3 + s a_i c_a - s Gx Lx (r1 + s r2) - s Gv Lv r2 - T_{hi,hi+1} c_a - ...,
  // the ghosts' terms moved to the right-hand side (x_j = c beyond the window), then
  // x2 = r2 + s x3 and x1 = r1 + s x2 (no division by s, so small steps lose nothing).
  // Order 2: T(s) x2 = r2 + s c_a - s Gx Lx r1 - T_{hi,hi+1} c_v, x1 = r1 + s x2.
  void Solve(const double* __restrict r, double* __restrict x, Clock c) const {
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

  // The path's solve (as Solve()) with the stepper's accumulation fused into the sweeps:
  // next += cj x (unless next is null) and estimate += bj x on every block of rows lo..hi, as
  // Accumulate() after Solve() computes them, bitwise. The right-hand side of each row is
  // formed in the forward sweep and the lower blocks in the backward one, so each row is
  // touched twice instead of in seven passes.
  void SolvePath(const double* __restrict r, double* __restrict x, Clock c, double cj, double bj,
                 double* __restrict next, double* __restrict estimate) const {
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

 private:
  static Scenario RestingLeader() {
    Scenario rest;
    rest.leader_velocity = 0.0;
    return rest;
  }

  std::int64_t n_, m_;
  bool third_, ring_;
  bool errors_ = true;
  Scenario rest_;
  PlatoonRhs rhs_;
  double s_ = 0.0;
  std::int64_t lo_ = 0, hi_ = -1;
  // The forces of the segment: d per vehicle (allocated with the first force), the vehicles
  // that have one, the constant ones, and the oscillators with their current power.
  struct Constant {
    std::int64_t vehicle;
    double value;
  };
  struct Sine {
    std::int64_t vehicle;
    double coefficient, omega, t0;  // the force is coefficient S (order 2) or coefficient K
  };
  void WriteForces() {
    for (const std::int64_t j : forced_) force_[static_cast<std::size_t>(j)] = 0.0;
    for (const Constant& c : constants_) force_[static_cast<std::size_t>(c.vehicle)] += c.value;
    for (std::size_t k = 0; k < sines_.size(); ++k) {
      const auto [sine, cosine] = phase_[k];
      force_[static_cast<std::size_t>(sines_[k].vehicle)] +=
          sines_[k].coefficient * (third_ ? cosine : sine);
    }
  }
  ZeroBuffer force_;
  std::vector<std::int64_t> forced_;
  std::vector<Constant> constants_;
  std::vector<Sine> sines_;
  std::vector<std::pair<double, double>> phase_;

  linalg::TridiagonalRows<double> rows_;
  linalg::ThomasLu<double> path_lu_;
  linalg::CyclicTridiagonalLu<double> ring_lu_;
};

// How the integrated state u relates to the user's state y: y_b = Offset(t, b) + Sign u_b.
// Path: Offset is the leader's state (z_0, z_0', z_0'' of the segment) and Sign = -1, so u
// holds the spacing errors and their derivatives, small wherever the platoon has settled; the
// vehicles beyond the window have u = C, the leader's motion relative to the far field. Ring:
// the members' mean motion, which moves on its own (L 1 = 0, so mean''' = -a mean'', order 2:
// mean'' = 0) and is carried exactly, so the tolerances act on the deviations from it.
struct Frame {
  bool ring = false;
  int order = 3;
  double friction = 0.0;
  FarField far;                        // path
  const Scenario* scenario = nullptr;  // path: the user's
  double a0 = 0.0;                     // path: the leader's acceleration on this segment
  std::array<double, 3> mean0{};       // ring: the mean of z, z', z'' at t = base
  double base = 0.0;                   // ring: the start of the segment (a jump moves the mean)

  bool errors = true;  // path: the error frame (else relative to the far field)

  double Sign() const { return ring || !errors ? 1.0 : -1.0; }
  double Offset(double t, int block) const {
    if (ring) return RingMean(t, block);
    if (!errors) return far.Block(block, t);
    if (block == 2) return a0;  // also at the segment's end, where Leader() has the next a0
    const LeaderState leader = scenario->Leader(t);
    return block == 0 ? leader.z : leader.v;
  }

  // Order 3: mean'' = w0 e^{-a t}, mean' = v0 + w0 (1 - e^{-a t}) / a,
  // mean = z0 + v0 t + w0 (a t - (1 - e^{-a t})) / a^2 (series for small a t, t^2/2 at a = 0).
  double RingMean(double time, int block) const {
    const double t = time - base;
    const double z0 = mean0[0], v0 = mean0[1], w0 = order == 3 ? mean0[2] : 0.0;
    const double x = friction * t;
    const double decay = std::exp(-x);
    const double one_minus = -std::expm1(-x);                      // 1 - e^{-a t}
    const double first = friction > 0 ? one_minus / friction : t;  // integral of e^{-a s}
    const double second = std::abs(x) < 1e-3 ? t * t * (0.5 - x / 6.0 + x * x / 24.0)
                                             : (x - one_minus) / (friction * friction);
    if (block == 0) return z0 + v0 * t + w0 * second;
    if (block == 1) return v0 + w0 * first;
    return w0 * decay;
  }
};

// Quintic Hermite basis on theta in [0, 1] for value, h * derivative and h^2 * second
// derivative at theta = 0 (first three) and theta = 1 (last three).
std::array<double, 6> HermiteBasis(double th) {
  const double t2 = th * th, t3 = t2 * th, t4 = t3 * th, t5 = t4 * th;
  return {1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5, th - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
          0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),  10.0 * t3 - 15.0 * t4 + 6.0 * t5,
          -4.0 * t3 + 7.0 * t4 - 3.0 * t5,        0.5 * (t3 - 2.0 * t4 + t5)};
}

// The buffers of one accepted step, in the frame's coordinates: x and f = x' at both ends,
// x'' (computed on demand), and the user's end state.
struct StepData {
  double t0 = 0.0, t1 = 0.0;
  const ZeroBuffer* x0 = nullptr;
  const ZeroBuffer* f0 = nullptr;
  const ZeroBuffer* x1 = nullptr;
  const ZeroBuffer* f1 = nullptr;
  ZeroBuffer* g0 = nullptr;
  ZeroBuffer* g1 = nullptr;
  Clock c0, c1;  // the leader (path) at both ends
};

VehicleRange DynamicRows(const ActiveWindow& window, bool ring, std::int64_t n);

// One accepted step seen through DenseStep in the user's quantities.
class RationalDenseStep final : public DenseStep {
 public:
  RationalDenseStep(const ErrorDynamics& dynamics, const PlatoonParams& params,
                    const Scenario& scenario, const Frame& frame, const ActiveWindow& window,
                    const StepData& data, const ZeroBuffer& y1, std::vector<double>& end)
      : dynamics_(dynamics),
        params_(params),
        scenario_(scenario),
        frame_(frame),
        window_(window),
        d_(data),
        y1_(y1),
        end_(end) {}

  double t0() const override { return d_.t0; }
  double t1() const override { return d_.t1; }
  const ActiveWindow& window() const override { return window_; }
  FarField far_field() const override { return frame_.far; }
  int blocks() const override { return params_.order; }

  const double* window_end_state() const override { return y1_.data(); }
  // The full end state, written on demand (O(N)): the window's part and the far field.
  const std::vector<double>& end_state() const override {
    if (!end_written_) {
      end_.assign(y1_.data(), y1_.data() + y1_.size());
      FillFarField(window_, frame_.far, d_.t1, params_.order, end_.data());
      end_written_ = true;
    }
    return end_;
  }

  void WindowPositionsAt(double t, double* z) const override {
    // The derivatives of x are f's block 0 and, since M's first block row is [0 I 0],
    // the second derivatives are f's block 1.
    const std::int64_t m = dynamics_.vehicles();
    Interpolate(t, 0, d_.x0->data(), d_.f0->data(), d_.f0->data() + m, d_.x1->data(), d_.f1->data(),
                d_.f1->data() + m, z);
    if (!frame_.ring) z[0] = scenario_.Leader(t).z;
  }

  void WindowStateAt(double t, double* y) const override {
    const std::int64_t m = dynamics_.vehicles();
    if (!second_derivatives_) {
      // u'' = M u' + B C' + E d' (C' = (z_0', z_0'', 0) on a segment; d' = 0 but for a
      // sine); f's ghosts hold the far value C'.
      const VehicleRange rows = DynamicRows(window_, frame_.ring, params_.n);
      const std::int64_t top = dynamics_.top_block() * m;
      dynamics_.Apply(d_.f0->data(), d_.g0->data(), rows.first, rows.last, {d_.c0.v, d_.c0.a, 0.0},
                      false);
      dynamics_.AddForceRates(d_.g0->data() + top, rows.first, rows.last, 1.0, d_.t0);
      dynamics_.Apply(d_.f1->data(), d_.g1->data(), rows.first, rows.last, {d_.c1.v, d_.c1.a, 0.0},
                      false);
      dynamics_.AddForceRates(d_.g1->data() + top, rows.first, rows.last, 1.0, d_.t1);
      second_derivatives_ = true;
    }
    for (int b = 0; b < params_.order; ++b) {
      const std::int64_t o = b * m;
      Interpolate(t, b, d_.x0->data() + o, d_.f0->data() + o, d_.g0->data() + o, d_.x1->data() + o,
                  d_.f1->data() + o, d_.g1->data() + o, y + o);
    }
    if (!frame_.ring) {
      const LeaderState leader = scenario_.Leader(t);
      y[0] = leader.z;
      y[m] = leader.v;
      if (params_.order == 3) y[2 * m] = d_.c0.a;
    }
  }

 private:
  // Block b of the user's state at t on the window from the Hermite interpolant of x's value
  // (p), derivative (d) and second derivative (dd) at both ends.
  void Interpolate(double t, int b, const double* p0, const double* d0, const double* dd0,
                   const double* p1, const double* d1, const double* dd1, double* out) const {
    const double h = d_.t1 - d_.t0;
    const double th = std::clamp((t - d_.t0) / h, 0.0, 1.0);
    const std::array<double, 6> w = HermiteBasis(th);
    const double w0 = w[0], w1 = w[1] * h, w2 = w[2] * h * h;
    const double w3 = w[3], w4 = w[4] * h, w5 = w[5] * h * h;
    const double offset = frame_.Offset(t, b);
    const double sign = frame_.Sign();
    for (const VehicleRange& r : window_.ranges()) {
      for (std::int64_t i = r.first; i <= r.last; ++i) {
        out[i] = offset + sign * (w0 * p0[i] + w1 * d0[i] + w2 * dd0[i] + w3 * p1[i] + w4 * d1[i] +
                                  w5 * dd1[i]);
      }
    }
  }

  const ErrorDynamics& dynamics_;
  const PlatoonParams& params_;
  const Scenario& scenario_;  // the user's
  const Frame& frame_;
  const ActiveWindow& window_;
  StepData d_;
  const ZeroBuffer& y1_;
  std::vector<double>& end_;
  mutable bool second_derivatives_ = false;
  mutable bool end_written_ = false;
};

// next += c u (unless next is null: the last power only enters the estimate), estimate += b u,
// on the window's rows of every block.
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

// max_k |estimate_k| / (atol + rtol max(|q_k|, |q_next_k|)) over the window's rows of every
// block, where q is what the tolerances act on: the spacing errors on the path (u itself in the
// error frame, C - x in the relative one), the deviations from the mean on the ring. NaN
// propagates as a failure.
double ErrorNorm(const ActiveWindow& window, std::int64_t m, int blocks, bool errors, Clock now,
                 Clock then, const double* __restrict x, const double* __restrict next,
                 const double* __restrict estimate, const SolverOptions& options) {
  double worst = 0.0;
  bool finite = true;
  const double sign = errors ? 1.0 : -1.0;
  for (int blk = 0; blk < blocks; ++blk) {
    const double q0 = errors ? 0.0 : now.Block(blk), q1 = errors ? 0.0 : then.Block(blk);
    for (const VehicleRange& r : window.ranges()) {
      for (std::int64_t k = blk * m + r.first; k <= blk * m + r.last; ++k) {
        const double scale = options.atol + options.rtol * std::max(std::abs(q0 + sign * x[k]),
                                                                    std::abs(q1 + sign * next[k]));
        const double e = std::abs(estimate[k]) / scale;
        worst = e > worst ? e : worst;
        finite &= e <= HUGE_VAL;
      }
    }
  }
  return finite ? worst : HUGE_VAL;
}

// The rows the dynamics act on: the window's, without the path leader (u_0 = 0).
VehicleRange DynamicRows(const ActiveWindow& window, bool ring, std::int64_t n) {
  if (ring) return {0, n};
  const VehicleRange span = window.span();
  return {std::max<std::int64_t>(span.first, 1), span.last};
}

}  // namespace

const RationalMethod& RationalMethod::Get() {
  static const RationalMethod method = Derive();
  return method;
}

std::complex<double> RationalMethod::Stability(std::complex<double> z) const {
  const std::complex<double> w = 1.0 / (1.0 - gamma * z);
  std::complex<double> sum = 0.0, power = 1.0;
  for (int j = 0; j < kPoles; ++j) {
    power *= w;
    sum += c[j] * power;
  }
  return sum;
}

bool RationalIntegratorApplies(const PlatoonParams& params, const Scenario&) {
  // The method's solves are the paper member's scalar tridiagonal ones (model/family.h).
  if (!params.paper_member()) return false;
  for (std::int64_t i = params.topology == Topology::kCircular ? 0 : 1; i <= params.n; ++i) {
    const VehicleParams v = params.Vehicle(i);
    if (!(v.friction >= 0 && v.gx >= 0 && v.gv >= 0)) return false;
  }
  return true;
}

double RationalSteadyOffset(const PlatoonParams& params, const Scenario& scenario) {
  params.Validate();
  scenario.Validate(params);
  if (params.topology == Topology::kCircular || !RationalIntegratorApplies(params, scenario)) {
    return 0.0;
  }
  double max_a0 = 0.0;
  if (scenario.kind == ScenarioKind::kProfile) {
    for (const ProfilePoint& point : scenario.profile)
      max_a0 = std::max(max_a0, std::abs(scenario.Leader(point.t).a));
  }
  // Order 2: a constant force d_j (step, pulse) holds gx_j (Lx e_d)_j = -d_j, the same
  // amplification of a constant forcing from one vehicle (a sine's, at its amplitude, is
  // bounded alike at low frequency); the offsets of several add at most.
  const bool forces = params.order == 2 && !scenario.disturbances.empty();
  if (max_a0 == 0.0 && !forces) return 0.0;
  // e_p is linear in a0: (Lx e_p)_i = b_i / gx_i with b_i = a_i (order 3) or 1 (order 2).
  // Lx on the followers is an irreducibly diagonally dominant M-matrix, so Thomas needs no
  // pivoting; for rho_x > 1/2 its last pivot is about ((1 - rho_x) / rho_x)^N and may round
  // to zero, when the offsets are beyond 1 / eps.
  const Coupling coupling(params);
  const std::int64_t n = params.n;
  linalg::TridiagonalRows<double> rows;
  rows.Resize(n);
  coupling.AssembleRows(
      1, n,
      [](const CouplingRow&) {
        return Coupling::RowTerms{0.0, 1.0, 0.0};
      },
      rows.sub.data(), rows.diag.data(), rows.sup.data());
  linalg::ThomasLu<double> lu;
  if (!lu.Factor(rows.sub.data(), rows.diag.data(), rows.sup.data(), n)) return HUGE_VAL;
  std::vector<double> e(static_cast<std::size_t>(n));
  const auto largest = [&] {
    lu.Solve(e.data());
    double worst = 0.0;
    for (const double x : e) worst = std::max(worst, std::abs(x));
    return worst;
  };
  double offset = 0.0;
  if (max_a0 > 0.0) {
    for (std::int64_t i = 1; i <= n; ++i) {
      const CouplingRow r = coupling.row(i);
      e[static_cast<std::size_t>(i - 1)] = (params.order == 3 ? r.friction : 1.0) / r.gx;
    }
    offset += largest() * max_a0;
  }
  if (forces) {
    for (const Disturbance& d : scenario.disturbances) {
      std::fill(e.begin(), e.end(), 0.0);
      e[static_cast<std::size_t>(d.vehicle - 1)] = 1.0 / coupling.row(d.vehicle).gx;
      offset += largest() * std::abs(d.amplitude);
    }
  }
  return std::isfinite(offset) ? offset : HUGE_VAL;
}

double RationalSymbolAbscissa(const PlatoonParams& params) {
  params.Validate();
  const std::int64_t size = params.vehicles();
  const std::int64_t modes = size / 2;  // m and N+1-m have the same real parts
  std::vector<double> phis;
  const auto add = [&](std::int64_t m) {
    phis.push_back(2.0 * std::numbers::pi * static_cast<double>(m) / static_cast<double>(size));
  };
  if (modes <= kSymbolWaves) {
    for (std::int64_t m = 1; m <= modes; ++m) add(m);
  } else {
    constexpr std::int64_t kLongest = 64;
    for (std::int64_t m = 1; m <= kLongest; ++m) add(m);
    const std::int64_t rest = kSymbolWaves - kLongest;
    for (std::int64_t k = 1; k <= rest; ++k) add(kLongest + (modes - kLongest) * k / rest);
  }
  const std::int64_t n = params.n;
  const bool identical = params.identical();
  const std::int64_t count = identical ? 1 : std::min(n, kSymbolVehicles);
  double worst = -HUGE_VAL;
  for (std::int64_t k = 0; k < count; ++k) {
    const std::int64_t i = identical ? 1 : 1 + (n - 1) * k / std::max<std::int64_t>(count - 1, 1);
    const VehicleParams v = params.Vehicle(i);
    const SymbolVehicle vehicle{v.friction, v.gx, v.gv, v.rho_x, v.rho_v, params.leader_coupling};
    for (const double phi : phis)
      worst = std::max(worst, SymbolMaxReal(vehicle, params.order, phi));
  }
  return worst;
}

double RationalNonNormality(const PlatoonParams& params) {
  params.Validate();
  // d_{i+1} / d_i = sqrt(left_{i+1} / right_i) symmetrizes the follower rows of Lx, with
  // left = 1 - rho and right = rho (the regular last row [-1, 1] has left = 1).
  double log_d = 0.0, lowest = 0.0, highest = 0.0;
  for (std::int64_t i = 1; i < params.n; ++i) {
    const double left = i + 1 == params.n ? 1.0 : 1.0 - params.Vehicle(i + 1).rho_x;
    const double right = params.Vehicle(i).rho_x;
    if (!(left > 0.0) || !(right > 0.0)) return HUGE_VAL;  // a one-way row: no symmetrizer
    log_d += 0.5 * std::log10(left / right);
    lowest = std::min(lowest, log_d);
    highest = std::max(highest, log_d);
  }
  return highest - lowest;
}

bool RationalNonNormalUnstable(const PlatoonParams& params) {
  return params.topology == Topology::kPath && RationalNonNormality(params) > kNonNormalDecades &&
         RationalSymbolAbscissa(params) > 0.0;
}

bool RationalIntegratorAccurate(const PlatoonParams& params, const Scenario& scenario,
                                const SolverOptions& options) {
  if (RationalNonNormalUnstable(params)) return false;
  return kRationalOffsetRounding * RationalSteadyOffset(params, scenario) <= options.atol;
}

namespace {

// The rational method behind the driver's Stepper interface. The state it integrates is x of
// the Frame (relative or error frame on the path); state() and the dense steps show the
// user's y.
//
// The active window (path): x is its far value wherever the motion has not arrived (zero in
// the relative frame), but each implicit solve spreads values along the whole platoon,
// decaying geometrically away from the window (T(s) is a diagonally dominant M-matrix). The
// window's solves cut the rows beyond it off (x = far value there). What that changes is bounded by
// the cut-off coupling: with T_W the window's block, the full solution x differs on the window by
// T_W^{-1} T_{W,out} x_out, so
//   |delta x_top| <= |T_{hi,hi+1}| |x_top(hi + 1)| / min alpha_i,  alpha_i >= 1,
// and the lower blocks (x2 = r2 + s x_top, x1 = r1 + s x2) by s and s^2 times that; beyond
// the window the full solution decays, so |x_top(hi + 1)| is at most the computed edge value
// (which the cut moves by about half of it). Each step monitors
//   max(1, s^(order-1)) |T_{hi,hi+1}| max |x_top - far| over the two edge rows
// (likewise at the lower edge; far is the far value, zero in the relative frame) for every
// solve, and grows the window and repeats the step until it is at most
// kWindowTruncation (atol + rtol |far|) / sum_j |c_j|: the step's result then moves by less
// than kWindowTruncation of the error control's scale there, well inside its own tolerance.
// In the error frame the edge rows hold values of the size of the far value, whose rounding
// in the solve (about 16 eps |T_{hi,hi+1}| |far|) the full run has too; the monitor does not
// act below it. After every step the window keeps a margin (which doubles whenever a step had
// to repeat) beyond the last vehicle whose state differs from the far field by that level.
constexpr double kWindowTruncation = 1e-3;
constexpr std::int64_t kInitialMargin = 32;

class RationalStepper final : public Stepper {
 public:
  RationalStepper(const PlatoonParams& params, const Scenario& scenario,
                  const SolverOptions& options)
      : params_(params),
        scenario_(scenario),
        relative_(RelativeScenario(scenario)),
        options_(options),
        method_(RationalMethod::Get()),
        dynamics_(params),
        m_(params.vehicles()),
        blocks_(params.order),
        ring_(params.topology == Topology::kCircular),
        window_(ActiveWindow::Full(m_, ring_)),
        x_(Size()),
        f_(Size()),
        x_new_(Size()),
        f_new_(Size()),
        g0_(Size()),
        g1_(Size()),
        next_(Size()),
        estimate_(Size()),
        powers_{ZeroBuffer(Size()), ZeroBuffer(Size())},
        y_(scenario.InitialState(params)),
        yu_(Size()),
        yu_new_(Size()) {
    // The estimate is C_7 gamma^-7 sum_j binom(7, j) (-1)^(7-j) W^j u.
    const double kappa = method_.error_constant / std::pow(method_.gamma, kPoles + 1);
    for (int j = 0; j <= kPoles + 1; ++j) {
      est_[j] = kappa * static_cast<double>(Binomial(kPoles + 1, j)) *
                ((kPoles + 1 - j) % 2 == 0 ? 1.0 : -1.0);
    }
    double sum_c = 0.0;
    for (const double c : method_.c) sum_c += std::abs(c);
    truncation_ = kWindowTruncation * options.atol / sum_c;
    frame_.ring = ring_;
    frame_.order = params.order;
    frame_.friction = params.friction;
    frame_.far = ScenarioFarField(scenario);
    frame_.scenario = &scenario_;
    for (std::int64_t i = 0; i < m_; ++i) {
      if (params.Vehicle(i).friction != params.friction) uniform_friction_ = false;
    }
    const bool driven = !ring_ && LeaderDrives(relative_);
    if (!ring_ && options.active_window && !(driven && params.leader_coupling != 0.0)) {
      // The vehicles that do not start in the far field, and the leader's neighbours.
      window_ = InitialSupport(params, y_, frame_.far, margin_);
      if (driven || window_.empty()) window_.Cover(1, margin_);
    }
    // While part of the platoon is in the far field the state relative to it is exactly zero
    // there; once the window holds every vehicle the error frame takes over, whose values
    // stay small however far the leader has gone (the relative state grows like z_0).
    if (!ring_ && !window_.full()) {
      frame_.errors = false;
      dynamics_.SetErrorFrame(false);
    }
    for (const VehicleRange& r : window_.ranges()) {
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t i = r.first; i <= r.last; ++i) yu_[b * m_ + i] = y_[b * m_ + i];
      }
    }
  }

  // The user's state: the initial one until the first step; after it, written on demand
  // from the window's part and the far field (O(N)).
  const std::vector<double>& state() const override {
    if (t_ > 0.0 && state_time_ != t_) {
      y_.assign(yu_.data(), yu_.data() + yu_.size());
      FillFarField(window_, frame_.far, t_, blocks_, y_.data());
      state_time_ = t_;
    }
    return y_;
  }

  // Steps and pulses of order 3 are jumps of z'' (those of order 2 constant forces of the
  // segment, ErrorDynamics::SetForces); BeginSegment follows and takes the new state into the
  // segment's frame. The disturbed vehicle joins the window.
  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) {
      if (!ring_) Grow(jump.index % m_, margin_);
      yu_[static_cast<std::size_t>(jump.index)] += jump.delta;
    }
  }

  // A new leader segment starts at t (Leader(t) reports its acceleration): new frame.
  void BeginSegment(double t) override {
    t_ = t;
    if (ring_) {
      // The ring's frame is the members' mean motion from t on (a jump moves it).
      frame_.base = t;
      for (int b = 0; b < params_.order; ++b) {
        double sum = 0.0;
        for (std::int64_t i = 0; i < m_; ++i) sum += yu_[b * m_ + i];
        frame_.mean0[b] = sum / static_cast<double>(m_);
      }
      // The closed-form mean with z'' decaying like e^{-a t} solves the ring only when every
      // member has the same friction; otherwise the frame carries the uniform motion alone
      // (an exact solution for any parameters, since L 1 = 0) and u the rest.
      if (!uniform_friction_) frame_.mean0[2] = 0.0;
    } else {
      frame_.a0 = scenario_.Leader(t).a;
      for (const Disturbance& d : relative_.disturbances) {
        if (d.t0 <= t) Grow(d.vehicle, margin_);
      }
    }
    // u = Sign (y - Offset) on the window, the far value in its ghosts.
    const VehicleRange rows = Rows();
    const double sign = frame_.Sign();
    for (int b = 0; b < blocks_; ++b) {
      const double offset = frame_.Offset(t, b);
      for (std::int64_t i = rows.first; i <= rows.last; ++i) {
        x_[b * m_ + i] = sign * (yu_[b * m_ + i] - offset);
      }
    }
    const Clock c = ClockAt(t);
    dynamics_.SetGhosts(x_.data(), rows.first, rows.last, c);
    dynamics_.SetForces(scenario_, t);
    Derivative(x_, f_, c);
  }

  Trial TryStep(double t, double h, double t_new) override {
    const double s = method_.gamma * h;
    double err = 0.0;
    for (;;) {
      const VehicleRange rows = Rows();
      dynamics_.ForcesAt(t);
      if (h != factored_h_ || rows.first != factored_.first || rows.last != factored_.last) {
        dynamics_.Factor(s, rows.first, rows.last);
        factored_h_ = h;
        factored_ = rows;
      }
      // next = sum_j c_j W^j u and the estimate, accumulated after each solve while the new
      // power is still in cache; the clock's powers (the far value of each) alongside.
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t k = b * m_ + rows.first; k <= b * m_ + rows.last; ++k) {
          next_[k] = 0.0;
          estimate_[k] = est_[0] * x_[k];
        }
      }
      Clock clock = ClockAt(t);
      const double* prev = x_.data();
      double edge = 0.0;
      for (int j = 1; j <= kPoles + 1; ++j) {
        double* cur = powers_[j % 2].data();
        clock = clock.Solve(s);
        dynamics_.NextForces(s);
        const bool in_solution = j <= kPoles;
        const double cj = in_solution ? method_.c[j - 1] : 0.0;
        double* next = in_solution ? next_.data() : nullptr;
        if (ring_ || !options_.fuse_passes) {
          dynamics_.Solve(prev, cur, clock);
          Accumulate(window_, m_, blocks_, cur, cj, est_[j], next, estimate_.data());
        } else {
          dynamics_.SolvePath(prev, cur, clock, cj, est_[j], next, estimate_.data());
        }
        edge = std::max(edge, EdgeRatio(cur, rows, s, clock));
        prev = cur;
      }
      solves_ += kPoles + 1;
      if (edge > 1.0 && !window_.full()) {
        // The cut-off part is not negligible: a wider window, and the step again.
        margin_ = std::min<std::int64_t>(2 * margin_, m_);
        const VehicleRange span = window_.span();
        if (dynamics_.cut_below() != 0.0) Grow(span.first, margin_);
        if (dynamics_.cut_above() != 0.0) Grow(span.last, margin_);
        ++window_repeats_;
        continue;
      }
      err = ErrorNorm(window_, m_, blocks_, frame_.errors, ClockAt(t), ClockAt(t_new), x_.data(),
                      next_.data(), estimate_.data(), options_);
      break;
    }
    if (!(err <= 1.0)) {  // also NaN
      rejected_last_ = true;
      return {false,
              h * (std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 7.0)) : 0.2)};
    }
    x_new_.swap(next_);
    const Clock c_new = ClockAt(t_new);
    dynamics_.ForcesAt(t_new);
    const VehicleRange rows = Rows();
    dynamics_.SetGhosts(x_new_.data(), rows.first, rows.last, c_new);
    Derivative(x_new_, f_new_, c_new);
    ToUser(t_new, x_new_, yu_new_);
    StepData data{t, t_new, &x_, &f_, &x_new_, &f_new_, &g0_, &g1_, ClockAt(t), c_new};
    step_.emplace(dynamics_, params_, scenario_, frame_, window_, data, yu_new_, end_);
    // Keep h when the controller asks for a small increase: the factors stay valid.
    double factor = err > 0 ? 0.9 * std::pow(err, -1.0 / 7.0) : 5.0;
    factor = std::clamp(factor, 0.2, rejected_last_ ? 1.0 : 5.0);
    if (factor >= 1.0 && factor <= 1.2) factor = 1.0;
    rejected_last_ = false;
    t_new_ = t_new;
    return {true, h * factor};
  }

  const DenseStep& step() const override { return *step_; }

  void Advance() override {
    x_.swap(x_new_);
    f_.swap(f_new_);
    yu_.swap(yu_new_);
    t_ = t_new_;
    if (window_.full()) return;
    // Keep the margin beyond the vehicles whose errors differ from the far field's by more
    // than the truncation level, and grow by a second margin at once, so that the factors
    // are rebuilt only every few steps.
    const Clock c = ClockAt(t_);
    std::array<double, 3> level{}, far{};
    for (int b = 0; b < blocks_; ++b) {
      level[b] = Level(std::abs(c.Block(b)));
      far[b] = frame_.errors ? c.Block(b) : 0.0;
    }
    const VehicleRange reached = window_.Extent([&](std::int64_t i) {
      if (i == 0) return false;
      for (int b = 0; b < blocks_; ++b) {
        if (std::abs(x_[b * m_ + i] - far[b]) > level[b]) return true;
      }
      return false;
    });
    if (reached.first < 0) return;
    const VehicleRange span = window_.span();
    if (reached.last + margin_ > span.last) Grow(reached.last, 2 * margin_);
    if (reached.first - margin_ < span.first) Grow(reached.first, 2 * margin_);
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kRational;
    stats.rhs_evaluations = evaluations_;
    stats.linear_solves = solves_;
  }

 private:
  std::size_t Size() const { return static_cast<std::size_t>(params_.state_size()); }

  // The rows the dynamics act on: the window's, without the path leader.
  VehicleRange Rows() const { return DynamicRows(window_, ring_, params_.n); }

  // The leader's motion relative to the far field at t, with the segment's acceleration
  // (also at the segment's end, where Leader() already reports the next one): the far value
  // of u on the path. Zero on the ring.
  Clock ClockAt(double t) const {
    if (ring_) return {};
    const LeaderState leader = relative_.Leader(t);
    return {leader.z, leader.v, frame_.a0};
  }

  // f = M u + B C on the window, and f's ghosts: the far value of u' = (C', C'', 0).
  void Derivative(const ZeroBuffer& u, ZeroBuffer& f, Clock c) {
    const VehicleRange rows = Rows();
    dynamics_.Apply(u.data(), f.data(), rows.first, rows.last, c, true);
    dynamics_.SetGhosts(f.data(), rows.first, rows.last, {c.v, c.a, 0.0});
    ++evaluations_;
  }

  // Grows the path's window to hold vehicle i with `margin` around it. The new vehicles are in
  // the far field at the current time: u = C, u' = C', and the user's state is the far field's.
  void Grow(std::int64_t i, std::int64_t margin) {
    const VehicleRange old = Rows();
    window_.Cover(i, margin);
    const VehicleRange rows = Rows();
    if (rows.first == old.first && rows.last == old.last) return;
    const Clock c = ClockAt(t_);
    const Clock dc{c.v, c.a, 0.0};
    const bool errors = frame_.errors;  // the relative frame's far field is zero
    const auto fill = [&](std::int64_t first, std::int64_t last) {
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t k = first; k <= last; ++k) {
          if (errors) {
            x_[b * m_ + k] = c.Block(b);
            f_[b * m_ + k] = dc.Block(b);
          }
          yu_[b * m_ + k] = frame_.far.Block(b, t_);
        }
      }
    };
    fill(rows.first, old.first - 1);
    fill(old.last + 1, rows.last);
    dynamics_.SetGhosts(x_.data(), rows.first, rows.last, c);
    dynamics_.SetGhosts(f_.data(), rows.first, rows.last, dc);
    if (window_.full() && !errors) SwitchToErrors();
  }

  // The window holds the whole platoon: from the relative frame to the error frame,
  // u = C - x and u' = C' - x' (the factors do not depend on the frame).
  void SwitchToErrors() {
    const Clock c = ClockAt(t_);
    const Clock dc{c.v, c.a, 0.0};
    for (int b = 0; b < blocks_; ++b) {
      for (std::int64_t i = 1; i < m_; ++i) {
        x_[b * m_ + i] = c.Block(b) - x_[b * m_ + i];
        f_[b * m_ + i] = dc.Block(b) - f_[b * m_ + i];
      }
    }
    frame_.errors = true;
    dynamics_.SetErrorFrame(true);
  }

  // The monitored bound on what the window's cut changes in this solve (see above), from the
  // edge rows' deviation from the far value c, as a fraction of what is allowed: the
  // truncation level, or the rounding of the solve at the edge, where u is the far value and
  // the rows' differences of it (|u| ~ |c_z| + s |c_v| + s^2 |c_a|) carry about eps |u| each;
  // a cut below that rounding is indistinguishable from the full run's own.
  double EdgeRatio(const double* x, VehicleRange rows, double s, Clock c) const {
    if (window_.full()) return 0.0;
    const double* top = x + dynamics_.top_block() * m_;
    const double far = frame_.errors ? c.Block(dynamics_.top_block()) : 0.0;
    const double lift = std::max(1.0, params_.order == 3 ? s * s : s);
    const double size = std::abs(c.z) + s * std::abs(c.v) + s * s * std::abs(c.a);
    constexpr double kEps = 2.220446049250313e-16;
    double ratio = 0.0;
    const auto check = [&](double cut, std::int64_t first, std::int64_t last) {
      if (cut == 0.0) return;
      const double limit = std::max(Level(size), frame_.errors ? 16.0 * kEps * cut * size : 0.0);
      for (std::int64_t i = first; i <= last; ++i)
        ratio = std::max(ratio, lift * cut * std::abs(top[i] - far) / limit);
    };
    check(std::abs(dynamics_.cut_above()), std::max(rows.first, rows.last - 1), rows.last);
    check(std::abs(dynamics_.cut_below()), rows.first, std::min(rows.last, rows.first + 1));
    return ratio;
  }

  // The truncation level for values of size `size`: kWindowTruncation of the error
  // control's scale atol + rtol |u|, shared among the step's powers.
  double Level(double size) const {
    return truncation_ * (1.0 + options_.rtol / options_.atol * size);
  }

  // The user's state at t on the window (and the path leader) from u.
  void ToUser(double t, const ZeroBuffer& u, ZeroBuffer& y) const {
    const double sign = frame_.Sign();
    for (int b = 0; b < blocks_; ++b) {
      const double offset = frame_.Offset(t, b);
      for (const VehicleRange& r : window_.ranges()) {
        for (std::int64_t i = r.first; i <= r.last; ++i) {
          y[b * m_ + i] = offset + sign * u[b * m_ + i];
        }
      }
    }
    if (!ring_) {
      const LeaderState leader = scenario_.Leader(t);
      y[0] = leader.z;
      y[m_] = leader.v;
      if (params_.order == 3) y[2 * m_] = frame_.a0;
    }
  }

  const PlatoonParams params_;
  const Scenario& scenario_;
  const Scenario relative_;
  const SolverOptions options_;
  const RationalMethod& method_;
  ErrorDynamics dynamics_;
  std::int64_t m_;
  int blocks_;
  bool ring_;
  ActiveWindow window_;
  std::int64_t margin_ = kInitialMargin;
  double truncation_ = 0.0;
  ZeroBuffer x_, f_, x_new_, f_new_, g0_, g1_, next_, estimate_;
  // The powers W^j u, j = 1..7, alternate between two buffers.
  std::array<ZeroBuffer, 2> powers_;
  mutable std::vector<double> y_;  // the user's state (state())
  mutable double state_time_ = 0.0;
  // The user's state at the current time and at the end of the step tried, on the window.
  ZeroBuffer yu_, yu_new_;
  std::vector<double> end_;  // the full end state, on demand
  std::array<double, kPoles + 2> est_{};
  Frame frame_;
  double t_ = 0.0, t_new_ = 0.0;
  double factored_h_ = -1.0;
  VehicleRange factored_{0, -1};
  bool rejected_last_ = false;
  bool uniform_friction_ = true;
  std::optional<RationalDenseStep> step_;
  std::int64_t evaluations_ = 0, solves_ = 0, window_repeats_ = 0;
};

}  // namespace

std::unique_ptr<Stepper> MakeRationalStepper(const PlatoonParams& params, const Scenario& scenario,
                                             const SolverOptions& options) {
  if (!params.paper_member()) {
    ThrowInvalid("integrator", "\"rational\"",
                 "covers the paper's member of the model family (plant paper, headway 0, "
                 "look-ahead 1, no feedforward); use \"dopri5\"");
  }
  if (!RationalIntegratorApplies(params, scenario)) {
    ThrowInvalid("integrator", "\"rational\"",
                 "needs friction, gx, gv >= 0 for every vehicle; use \"dopri5\"");
  }
  if (RationalNonNormalUnstable(params)) {
    ThrowInvalid("integrator", "\"rational\"",
                 fmt::format("is not accurate on this path: it is strongly non-normal (the "
                             "similarity that symmetrizes Lx has condition 1e{:.1f} > 1e{:.0f}) "
                             "and its symbol has a root with real part {} > 0, so the method's "
                             "rounding grows along the platoon whatever the tolerance; use "
                             "\"dopri5\"",
                             RationalNonNormality(params), kNonNormalDecades,
                             FormatNumber(RationalSymbolAbscissa(params))));
  }
  if (!RationalIntegratorAccurate(params, scenario, options)) {
    const double offset = RationalSteadyOffset(params, scenario);
    ThrowInvalid("integrator", "\"rational\"",
                 fmt::format("cannot meet atol = {}: under the leader's acceleration the steady "
                             "spacing errors reach {} m, so the path amplifies the method's "
                             "rounding to about {} m (rho_x > 1/2 makes them grow "
                             "geometrically with N); use \"dopri5\"",
                             FormatNumber(options.atol), FormatNumber(offset),
                             FormatNumber(kRationalOffsetRounding * offset)));
  }
  return std::make_unique<RationalStepper>(params, scenario, options);
}

}  // namespace platoon
