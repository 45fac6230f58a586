#pragma once
// The delayed platoon in the time domain (issue 24, item 5): the linear delay equation of
// FamilyModel::VisitDelayed,
//   x'(t) = sum_k A_k x(t - tau_k) + sum_k B_k (z_0, z_0', z_0'')(t - tau_k) [+ d_j forcing],
// integrated by the method of steps on Dormand-Prince 5(4) (the tableau of Boost.Odeint's
// runge_kutta_dopri5, written out in delay_stepper.cc because every stage reads the history)
// with its continuous extension (Hairer, Norsett and Wanner, Solving ODEs I, II.6, order 4).
//
// - Overlapping steps (SolverOptions::delay_overlap, the default): steps may pass the smallest
//   positive delay tau_min; the arguments past the step's start read the step's own continuous
//   extension by fixed-point sweeps over the stages (Hairer, Norsett and Wanner I, II.17), the
//   first from the last step's extension extrapolated, stopped once h |k_s^(j) - k_s^(j-1)| <=
//   0.01 of the error control's scale in every stage and component (or once the measured
//   contraction says the next sweep would move them less than that), the step rejected (h / 2)
//   after 4 sweeps unsettled. Step cap (delay_overlap false): no step is longer than tau_min,
//   so a stage at t + c h reads x(t + c h - tau) with t + c h - tau <= t: every delayed value
//   comes from a finished step (or the history before 0), and no iteration is needed.
// - History: before t = 0 the platoon is in the scenario's initial equilibrium, the motion
//   z_i(s) = z_i(0) + v_i(0) s, z_i' = v_i(0), z_i'' = U_i = 0 (uniform motion at v(0) with gaps
//   d + h v(0) for the profile, at rest for the leader step; the initial scenario's placement at
//   rest). The leader is the scenario's at every t (Scenario::Leader: at rest before 0 for the
//   step, the profile's v(0) motion), never interpolated. After 0 the history is the continuous
//   extension of the accepted steps, kept while it reaches back to t - tau_max and pruned
//   behind it: kHistoryBytesPerValue = 40 bytes per state component per step kept (the five
//   coefficients of the interpolant), i.e. 120 bytes per vehicle per step for the third-order
//   plants and 160 with feedforward; the run reports its peak as SolverStats::history_bytes.
// - Discontinuities: a kink of the leader (its step at 0, every profile point), a disturbance
//   switch or the start propagates to t0 + sum of delays, one derivative smoother per delay.
//   Steps land on every t0 + k_1 tau_1 + ... + k_D tau_D with 1 <= k_1 + ... + k_D <= kLevels
//   (kLevels = 6, the method's order plus one) for the distinct delays tau_d of the equation
//   (DelayBreakpoints). With many distinct per-vehicle delays only the kMaxTrackedDelays
//   smallest are tracked, and at most kMaxBreakpointsPerOrigin points per origin (the levels in
//   increasing order, a level that would pass the cap is left out): the kinks not tracked are
//   crossed by the error control, which rejects and shrinks the steps there, so the tolerance
//   still holds at the cost of steps.
// - Accuracy: the error control's |err_i| <= atol + rtol max(|y_i(t)|, |y_i(t + h)|) per step,
//   plus the interpolation error of the continuous extension (order 4, local O(h^5)) in every
//   delayed value; measured against an independent RK4 method of steps in
//   tests/simulation/delay_integrator_test.cc.
// - The rational method refuses delays; auto and dopri5 take this integrator. The active window
//   (SolverOptions::active_window) integrates only the vehicles the motion has reached while
//   the rest are exactly at rest (delay_stepper.cc, bitwise the full run): a platoon that
//   starts at rest (the leader step). With a sensing delay a platoon in uniform motion is not at
//   rest in the moving frame (the measured gap is short by v theta_s), so for the profile every
//   vehicle is integrated.

#include <cstdint>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"

namespace platoon {

inline constexpr int kDelayLevels = 6;
inline constexpr int kMaxTrackedDelays = 16;
inline constexpr std::int64_t kMaxBreakpointsPerOrigin = 4096;
inline constexpr std::int64_t kHistoryBytesPerValue = 40;
// The most history samples a run may keep (bad input beyond).
inline constexpr double kMaxHistorySamples = 1e8;

// The distinct positive delays of the delay equation (FamilyModel::VisitDelayed), increasing.
std::vector<double> EquationDelays(const PlatoonParams& params);

// The history samples a run keeps when every step is at the cap tau_min: the state size times
// the steps that span the largest delay, state_size x (tau_max / tau_min + 1). 0 without
// delays.
double DelayHistorySamples(const PlatoonParams& params);

// Throws std::invalid_argument naming the largest delay's field when DelayHistorySamples
// exceeds kMaxHistorySamples.
void ValidateDelayHistory(const PlatoonParams& params);

// The breakpoints in (0, t_end) of a delayed run (see the top): the scenario's
// (Scenario::Breakpoints) and their delayed images, increasing and distinct.
std::vector<double> DelayBreakpoints(const PlatoonParams& params, const Scenario& scenario,
                                     double t_end);

}  // namespace platoon
