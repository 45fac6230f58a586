#pragma once
// An L-stable integrator of order 6 for the linear dynamics of the platoon, exact up to its
// error control and much faster than an explicit method on this problem.
//
// Why: the dynamics are linear. On the path the leader's state C = (z_0, z_0', z_0'') obeys
// C' = A C with A nilpotent while its acceleration is constant (all of a leader step or an
// initial displacement, each segment of a velocity profile), and the method integrates the
// augmented system (u, C)' = [[M, B], [0, A]] (u, C), which is linear and homogeneous:
//  - the error frame: u = (e, e'[, e'']), the spacing errors e_i = z_0 - z_i, with
//    M u = (u', u'', -a u'' - gx Lx u - gv Lv u') (eq. overallSystemPath in error form; order 2
//    without the friction block) and B C = a_i z_0'' in e''' (z_0'' in e'' for order 2);
//  - the relative frame, while part of the platoon is in the far field (active_window.h):
//    x = y - F, exactly zero where the motion has not arrived, driven by the leader through
//    row 1's leader column of Lx and Lv. Once the active window holds every vehicle the error
//    frame takes over: its values stay small however far the leader has gone.
// No steady errors under the leader's acceleration are needed (they grow geometrically with N
// for rho_x > 1/2). On the ring u is the state minus the members' mean motion (known in closed
// form), and u' = M u.
// Explicit Runge-Kutta methods (dopri5) are held to h ~ 0.65 s by the oscillatory modes with
// |nu| ~ 4.5, while the transient lasts ~10^4 s.
//
// Method: one step is y(t + h) ~ R(h M) y(t) with the multiple-pole rational approximation
// of exp (Norsett's restricted Pade approximant; Hairer & Wanner, Solving ODEs II, IV.6)
//   R(z) = sum_{j=1..6} c_j (1 - gamma z)^{-j},
// with gamma = 1/x_3 (x_3 the third root of the Laguerre polynomial L_6), which makes
// R(z) - e^z = O(z^7) (order 6), R(inf) = 0 and |R(z)| <= 1 for Re z <= 0 (L-stability).
// Applying it needs the powers W^j y, W = (I - gamma h M)^{-1}: six solves with one matrix
// (on the path of the augmented matrix: the leader's block is solved in closed form and adds
// s B C). Eliminating e and e' reduces each solve to one tridiagonal system of size N,
//   (alpha I + beta Lx + delta Lv) u = r,  alpha > 0,
// strictly diagonally dominant (Lx, Lv have zero row sums), so Thomas' algorithm without
// pivoting is stable (on the ring, the circulant via Sherman-Morrison); a step costs O(N).
// Active window (path, SolverOptions::active_window): only the vehicles the motion has reached,
// with the rows beyond cut off (their far value in the error frame); the cut is monitored on
// every solve and kept below 1e-3 of the error control's scale of the step's result (the bound
// is stated at the stepper, rational_stepper.cc).
// Error estimate: the local error's leading term C_7 (hM)^7 y, evaluated as
// C_7 gamma^-7 (W - I)^7 y (one more solve), which equals it to leading order and stays
// bounded on stiff modes; its round-off floor is about 1e-14 max|y|, so tolerances below about
// 1e-11 cost many more steps (dopri5 is the better choice there). Dense output: on each step every
// component is the quintic Hermite interpolant of its value, first and second derivative at both
// ends (the first derivative is M y, and the derivatives of positions are state components).
// The tolerances apply to the spacing errors e_i = z_0 - z_i and their derivatives on the path
// (in the relative frame e = C - x), to the deviations from the mean on the ring.

#include <array>
#include <complex>
#include <cstdint>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/solver.h"

namespace platoon {

// The method's constants, derived once at first use (extended precision).
struct RationalMethod {
  static constexpr int kPoles = 6;  // multiplicity of the pole 1/gamma; also the order
  double gamma = 0.0;               // 1/x_3, x_3 the third root of L_6
  std::array<double, kPoles> c{};   // R(z) = sum_j c[j-1] (1 - gamma z)^-j
  double error_constant = 0.0;      // C_7: R(z) - e^z = C_7 z^7 + O(z^8)
  // The error estimate C_7 gamma^-7 sum_j binom(7, j) (-1)^(7-j) W^j u of both steppers (the
  // paper member's and the family's): its weights, j = 0..7.
  std::array<double, kPoles + 2> error_weights{};

  static const RationalMethod& Get();
  // R(z) for complex z (for tests of the order and stability).
  std::complex<double> Stability(std::complex<double> z) const;
};

// Integrator::kAuto takes the rational method only for rtol at or above this floor; below
// it the error estimate's round-off makes steps needlessly small.
inline constexpr double kRationalRtolFloor = 1e-11;

// The model family's other members (model/family.h; path only, no disturbances) run the same
// method on their full linear system y' = A y + B C(t) in the user's frame, the leader's
// C = (z_0, z_0', z_0'') as augmented states: each solve eliminates every vehicle's chain to one
// unknown per vehicle, a banded system (look-ahead r below the diagonal, 1 above) factored once
// per step size with partial pivoting, O(N r) a step; on a one-way path (rho_x = rho_v = 0) the
// system is lower triangular and one forward sweep solves it. An active window only on one-way
// paths at rest beyond their initial support, and the tolerances act on the user's state as
// for dopri5. Their accuracy rule is RationalFamilyNonNormality.
//
// True when the rational integrator can run this case. The paper's member: friction, gx, gv >= 0
// for every vehicle
// (the diagonal dominance of the solves). Every scenario of both topologies qualifies with the
// paper's gains, with any disturbances: steps and pulses of order 3 are jumps of z'' at their
// switching times, those of order 2 constant forces, and a sine an oscillator, which the
// method carries as states of its augmented linear system. False with any delay (a delay
// equation needs the history of the method of steps, delay_integrator.h) and with a sinusoidal
// leader (Scenario::sine_amplitude; its steps take the leader's velocity piecewise linear).
bool RationalIntegratorApplies(const PlatoonParams& params, const Scenario& scenario);

// Under a constant leader acceleration a0 the spacing errors head for their steady value e_p
// (gx_i (Lx e_p)_i = a_i a0): |e_p| / |a0| measures how much the path amplifies a constant
// forcing along the platoon, and for rho_x > 1/2 it grows geometrically with N (|Lx^-1 1| ~
// 1e10 at N = 28, rho_x = 0.69). The method's rounding, about 1e-14 of the state per step
// (against 1e-16 for dopri5), is amplified alike: measured, a profile on N = 38, rho_x = 0.65
// (|e_p| ~ 1e10) was off by 2e-6 to 8e-6 of the state at every tolerance from 1e-8 to 1e-11,
// with and without the active window, where dopri5 converged. RationalSteadyOffset() is
// max_i |e_p,i| over the scenario's segments (0 without leader acceleration), plus, for
// order 2, the steady offsets of the disturbances' forces at their amplitude (gx_j (Lx e_d)_j
// = -A_j, amplified alike);
// RationalIntegratorAccurate() requires kRationalOffsetRounding * that <= atol. auto takes
// dopri5 otherwise, and the rational integrator, when asked for, refuses the case. (The rule
// is conservative for rho_x = 1/2, where |e_p| grows like N^2 without that amplification.)
inline constexpr double kRationalOffsetRounding = 64.0 * 2.220446049250313e-16;
double RationalSteadyOffset(const PlatoonParams& params, const Scenario& scenario);
//
// A path that is both strongly non-normal and has an unstable symbol (model/symbol.h): its
// pseudospectra reach into the right half plane, and the rounding of the method's implicit
// solves and power combinations (about 1e-14 of the state per step, against 1e-16 for dopri5)
// can grow along the platoon by many orders. Measured: N = 53, rho_x = 0.767, order 2, a leader
// step gave errors of 1e-3 of the state at every tolerance from 1e-6 to 1e-12, where dopri5
// converged with the tolerance. No one-step error estimate sees this, so
// RationalIntegratorAccurate() also rejects (RationalNonNormalUnstable) a path with
//  - RationalNonNormality() > kNonNormalDecades: log10 of the condition number of the diagonal
//    similarity D that symmetrizes the followers' Lx (d_{i+1}/d_i = sqrt((1 - rho_{i+1})/rho_i);
//    (rho/(1-rho))^{N/2} for identical vehicles) above 10; and
//  - RationalSymbolAbscissa() > 0: the largest real part of the symbol's roots over the wave
//    numbers phi = 2 pi m / (N + 1), m = 1..(N+1)/2 (at most kSymbolWaves of them: the 64
//    longest waves and the rest evenly spaced), for each vehicle's own coefficients (at most
//    kSymbolVehicles vehicles, evenly spaced); with identical vehicles the ring's
//    CircularMaxReal of the same size.
// The limit is measured, not derived: the paper's Fig. pathCircResp (b) (N = 70, rho = 0.33,
// cond D = 1e10.7) was off by 1.2e-5 of the state at rtol = 1e-8, 1000 times its tolerance;
// in 3000 random paths of the differential test (N <= 60, rho in [0.2, 0.8]) the three whose
// error exceeded 1e-6 of the state (up to 1.8e-3) had cond D from 1e13.2 and abscissas of 0.3
// to 0.7; the paper's asymmetric strategy (N = 100, rho = 0.4, cond D = 1e8.8) stays within
// its tolerance (1.2e-8 of the state at rtol = 1e-8, converging with it). Most paths beyond
// both limits were still accurate, so the rule is conservative. rho_x = 1/2 (the paper's
// designs) keeps the method, and so does the ring (normal).
inline constexpr double kNonNormalDecades = 10.0;
inline constexpr std::int64_t kSymbolWaves = 4096;
inline constexpr std::int64_t kSymbolVehicles = 256;
double RationalNonNormality(const PlatoonParams& params);
double RationalSymbolAbscissa(const PlatoonParams& params);
bool RationalNonNormalUnstable(const PlatoonParams& params);
// The family's other members: the non-normality measure above for both asymmetries
// (max over rho_x and rho_v), 0 for a one-way path (rho_x = rho_v = 0 for every follower: its
// rows read only the vehicles ahead and the leader, nothing travels backwards), +inf when one-
// and two-way rows mix. RationalIntegratorAccurate() requires it <= kNonNormalDecades (the
// family's symbol is not the paper's, so the abscissa is not consulted: conservative); the
// steady-offset rule is the paper member's error frame's and does not apply.
double RationalFamilyNonNormality(const PlatoonParams& params);
// The scenarios the rational method carries: constant leader acceleration between breakpoints
// and step, pulse or sine forces. Throws "integrator = "rational" is invalid: ..." for the
// spline leader (scenario positions) and for a sampled disturbance, which need dopri5.
void RequireRationalScenario(const Scenario& scenario);

bool RationalIntegratorAccurate(const PlatoonParams& params, const Scenario& scenario,
                                const SolverOptions& options);

// The integrator itself is a Stepper (stepper.h: MakeRationalStepper), run by Simulate()'s
// step loop like dopri5.

}  // namespace platoon
