#pragma once
// How a stability verdict was reached: the basis of StabilityVerdict (frequency.h) and of
// FamilyStability (family_stability.h). One name table, StabilityBasisName: "vehicle blocks",
// "argument principle", "dense spectrum", "circular modes", "undecided" (the words of every
// JSON and text output).

#include <string_view>

namespace platoon {

enum class StabilityBasis {
  // Predecessor following (rho_x = rho_v = 0 for every follower): the system matrix is block
  // lower triangular in the vehicles, so its poles are the roots of each vehicle's own
  // polynomial (D_i(s) - own terms; degree 2 to 4), exact and O(N).
  kVehicleBlocks,
  // Bidirectional members: the zeros of det P(s) (family_transfer.h) in the right half plane
  // counted by the argument principle. With no zero on the imaginary axis, arg det P(j w) grows
  // by (n_L - n_R) pi / 2 from w = 0 to infinity (n_L + n_R = deg = blocks N). The phase is
  // followed from w = 0 in steps of min(w / 16, R / (16 deg)) up to 2 R (R = PoleBound,
  // |pole| <= R; the poles' imaginary parts are about 2 R / deg apart; geometric steps near the
  // origin, where a long platoon's slowest modes sit), each halved while the sampled change
  // exceeds pi / 4; the two steps around every local minimum of the sampled |det P| (a pole near
  // the axis) are followed again 256 times finer, and the whole count is repeated with half the
  // base step until two consecutive counts agree (down to 1/512); beyond 2 R no pole is nearer than w - R, so a step of (pi / 4)(w - R) / deg
  // turns the phase by less than pi / 4 (each of the deg factors (j w - lambda) by less than
  // that step over its distance), up to w_end = R / sin(pi / (8 deg)), beyond which
  // arg(det P(j w) / (j w)^deg) stays within pi / 8 of 0. A step halved below 1e-13 w (a pole on
  // or within rounding of the axis) or a total that is not a whole number of quarter turns
  // leaves the verdict undecided. O(N) per step, about 100 deg steps: O(N^2). Delayed members
  // (a delay equation): the count of analysis/delay_stability.h, with its exact high-frequency
  // part.
  kArgument,
  // The dense eigenvalues of the follower block (the reference of the tests), blocks N <= 1200.
  kDense,
  // The ring: the roots of the circular modes' cubics (circular_spectrum.h).
  kCircularModes,
  kUndecided,
};
std::string_view StabilityBasisName(StabilityBasis basis);

}  // namespace platoon
