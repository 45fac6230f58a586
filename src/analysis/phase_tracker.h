#pragma once
// Internal to the frequency files of the analysis layer: the argument principle on the phase
// of a determinant along the imaginary axis, shared by the path (DecideFrequencyStability) and
// the ring with per-vehicle parameters (DecideRingStability).

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "platoon/analysis/frequency.h"
#include "scaled_complex.h"

namespace platoon::frequency_detail {

// The zeros to count: those of a polynomial D(s) with real coefficients whose leading term is
// s^degree, all of modulus below pole_bound.
struct PhaseProblem {
  std::int64_t degree = 0;
  double pole_bound = 0.0;
  // The line Re s = shift along which the phase is followed: the zeros counted are those with
  // Re s >= shift (0: the closed right half plane). |shift| <= pole_bound.
  double shift = 0.0;
  // D(shift + j omega) as m 2^e (|m| of order one, or 0).
  std::function<cd(double omega, std::int64_t* exponent)> determinant;
  // The identical-vehicle path: its closed form det P = r_dom^(N-1) m / (r_dom - r_sub) is
  // followed wherever it is accurate (see PhaseTracker in phase_tracker.cc). Null: D alone.
  const TransferFunction* closed_form = nullptr;
  // The fastest turns of the phase are noted (StabilityVerdict::near_axis_poles) where the
  // rate |d arg D / d omega| times omega exceeds this: a zero closer to the line than
  // omega / turn_threshold.
  double turn_threshold = 1e3;
  // Words of the reasons: whose poles they are ("the path platoon") and what D(0) = 0 means.
  std::string poles_of;
  std::string zero_at_origin;
};

// The number of zeros of D with Re s >= problem.shift (the closed right half plane for shift 0)
// by the argument principle (the method of DecideFrequencyStability, frequency.h) along the
// line s = shift + j omega, as a verdict with basis kArgument. D has real coefficients, so
// D(shift) is real and D(shift - j omega) = conj D(shift + j omega): the phase from omega = 0
// to infinity grows by (n_left - n_right) pi / 2 as on the imaginary axis.
StabilityVerdict CountByArgument(const PhaseProblem& problem);

// The count costs O(order N^2) for per-vehicle parameters: above this `work` = order N^2 it is
// not run by default.
inline constexpr double kArgumentWorkLimit = 5e7;  // the reasons' text says 5e7
// The undecided verdict for `work` above kArgumentWorkLimit: "not decided for <what> with
// <size> = <work> > 5e7 (the count costs O(N^2))<advice>".
StabilityVerdict TooCostlyToCount(double work, std::string_view what, std::string_view size,
                                  std::string_view advice);

}  // namespace platoon::frequency_detail
