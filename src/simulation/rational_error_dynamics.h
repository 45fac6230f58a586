#pragma once
// Internal to the simulation layer: the rational method's error dynamics and its frame (the
// leader's clock, the relative and error coordinates, the far field), shared by its pieces:
// rational_error_dynamics.cc (the dynamics, its forces and ghosts, the frame), rational_solves.cc
// (the banded solves with I - s M, fused or not with the stepper's accumulation),
// rational_dense_output.cc and rational_stepper.cc.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "platoon/common/zero_buffer.h"
#include "platoon/linalg/tridiagonal.h"
#include "platoon/model/coupling.h"
#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/active_window.h"
#include "platoon/simulation/platoon_rhs.h"

namespace platoon::rational_detail {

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
             bool forced) const;

  // The frame of the path's state: the spacing errors u (true), or the state relative to the
  // far field x = y - F (false), in which the leader drives row 1 through the leader column
  // B of Lx and Lv (B C = gx_1 left_1 z_0 + gv_1 left_1 z_0') and every vehicle the motion has
  // not reached is exactly zero (so the ghosts are zero too). Leader coupling, which makes
  // every row a leader's neighbour, is only integrated in the error frame.
  void SetErrorFrame(bool errors) { errors_ = errors; }
  bool error_frame() const { return errors_; }

  // out_1 += scale (B C) (relative frame).
  void AddDrive(double* out, std::int64_t lo, std::int64_t hi, double scale, Clock c) const;

  // out_i += scale a_i a0 (order 3; scale a0 for order 2) on rows lo..hi.
  void AddForcing(double* out, std::int64_t lo, std::int64_t hi, double scale, double a0) const;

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
  void SetForces(const Scenario& scenario, double t);
  // The forces at t, from the oscillators' exact phase (the powers of a step start here).
  void ForcesAt(double t);
  // The next power of the oscillators, (I - s Omega)^-1 q, and the forces from it.
  void NextForces(double s);
  // out_i += scale d_i'(t) on rows lo..hi: the forces' rates (the constants' are zero), for
  // u'' = M u' + B C' + E d' of the dense output.
  void AddForceRates(double* out, std::int64_t lo, std::int64_t hi, double scale, double t) const;
  // The forces per vehicle in the current frame's sign (nullptr: none this segment), and
  // out_i += scale (E d)_i on rows lo..hi, every row alike, as the fused solve adds them.
  const double* forces() const { return forced_.empty() ? nullptr : force_.data(); }
  double force_sign() const { return !ring_ && errors_ ? -1.0 : 1.0; }
  void AddForces(double* out, std::int64_t lo, std::int64_t hi, double scale) const;

  // Writes the far value c (block by block) into the ghost entries of the window lo..hi.
  void SetGhosts(double* u, std::int64_t lo, std::int64_t hi, Clock c) const;

  // The banded solves (rational_solves.cc).
  //
  // Factors T(s) = diag(alpha_i) + beta Gx Lx + delta Gv Lv on rows lo..hi (path; the whole
  // ring): order 3 has (alpha_i, beta, delta) = (1 + s a_i, s^3, s^2), order 2 (1, s^2, s).
  // With non-negative gains and frictions T(s) is strictly diagonally dominant by rows (Lx, Lv
  // have zero row sums), so Thomas' algorithm needs no pivoting.
  void Factor(double s, std::int64_t lo, std::int64_t hi);
  // T's entries that couple the window's first and last row to the ghosts beyond them
  // (T_{lo,lo-1}, T_{hi,hi+1}; 0 where the window reaches the platoon's end).
  double cut_below() const { return !ring_ && lo_ > 1 ? rows_.sub.front() : 0.0; }
  double cut_above() const { return !ring_ && hi_ < n_ ? rows_.sup.back() : 0.0; }

  // u = (I - s M)^{-1} (r + s B C) on the factored rows, with s and the rows from the last
  // Factor(); r's ghosts hold its far value, and u's are set to c (the clock's power, the far
  // value of u). Order 3: with r = (r1, r2, r3) the last block solves
  //   T(s) x3 = r3 + s a_i c_a - s Gx Lx (r1 + s r2) - s Gv Lv r2 - T_{hi,hi+1} c_a - ...,
  // the ghosts' terms moved to the right-hand side (x_j = c beyond the window), then
  // x2 = r2 + s x3 and x1 = r1 + s x2 (no division by s, so small steps lose nothing).
  // Order 2: T(s) x2 = r2 + s c_a - s Gx Lx r1 - T_{hi,hi+1} c_v, x1 = r1 + s x2.
  void Solve(const double* __restrict r, double* __restrict x, Clock c) const;

  // The path's solve (as Solve()) with the stepper's accumulation fused into the sweeps:
  // next += cj x (unless next is null) and estimate += bj x on every block of rows lo..hi, as
  // Accumulate() after Solve() computes them, bitwise. The right-hand side of each row is
  // formed in the forward sweep and the lower blocks in the backward one, so each row is
  // touched twice instead of in seven passes.
  void SolvePath(const double* __restrict r, double* __restrict x, Clock c, double cj, double bj,
                 double* __restrict next, double* __restrict estimate) const;

 private:
  // The blocks of a solve and the rows of its reduced right-hand side (rational_solves.cc).
  struct Blocks;
  Blocks SolveBlocks(const double* r, double* x) const;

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
  void WriteForces();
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
  double Offset(double t, int block) const;
  double RingMean(double time, int block) const;
};

// The rows the dynamics act on: the window's, without the path leader (u_0 = 0).
VehicleRange DynamicRows(const ActiveWindow& window, bool ring, std::int64_t n);

// The stepper's accumulation when the solve is not fused with it (rational_solves.cc):
// next += c u (unless next is null: the last power only enters the estimate), estimate += b u,
// on the window's rows of every block.
void Accumulate(const ActiveWindow& window, std::int64_t m, int blocks, const double* __restrict u,
                double c, double b, double* __restrict next, double* __restrict estimate);

}  // namespace platoon::rational_detail
