#pragma once
// The number of characteristic roots of a delayed platoon (model/family.h) in the closed right
// half plane, by the argument principle along the imaginary axis (issue 24, item 2).
//
// The delay equation x'(t) = sum_k A_k x(t - tau_k) of a member is retarded: in the Laplace form
// P(s) (analysis/family_transfer.h) row i has the diagonal D_i(s) of degree d_i (3, 4 with
// feedforward, 2 for order 2) with leading coefficient lc_i > 0, and every other entry, the own
// delayed term included, is a polynomial of lower degree times some e^{-s tau}, |e^{-s tau}| <= 1
// for Re s >= 0. Hence
//   f(s) = det P(s) / prod_i lc_i (s + sigma)^{d_i}   (any sigma > 0)
// is analytic in Re s >= 0 and tends to 1 on the right half plane's arc, and the number of its
// zeros there (the characteristic roots, P's factors e^{-s phi} being nonzero) is
//   Z = -(1/pi) Delta_{w = 0..inf} arg f(j w)          (f(-jw) = conj f(jw)).
// The high-frequency part is exact, not sampled. On the axis |e^{-j w tau}| = 1, so the moduli of
// a row do not depend on the delays, and with
//   q(w) = max_i sum_{j} |P_ij(j w) - [i = j] D_i(j w)| / |D_i(j w)|
// the bound B_i(w) >= row i's ratio, formed from |c_z| + |c_v| w + |c_a| w^2 over |D_i| >= w^{d_i}
// / lc_i (and the feedforward's w^2 (w + p) / q), is a sum of negative powers of w, decreasing;
// Omega is where max_i B_i first falls to 1/2 (doubling and bisection), so q(w) <= 1/2 for every
// w >= Omega. There the elimination of D^-1 P = I + E without row exchanges keeps every Schur
// complement's row i within |s_ii - 1| + sum_{j != i} |s_ij| <= q (one step adds |e_i1| times a
// ratio <= 1 to row i's deviation while removing |e_i1|), so every pivot u_k of I + E lies in
// the disc |u_k - 1| <= q < 1: arg det(I + E(j w)) = sum_k Arg u_k(w) is continuous on
// [Omega, inf) and tends to 0. With arg D_i(j w) = pi + atan(w / p_i) [+ atan(h w)],
//   pi Z = -Delta_{0..Omega} arg det P - sum_i [pi/2 - atan(Omega / p_i) (+ pi/2 - atan(h Omega))]
//          + sum_k Arg u_k(j Omega) + deg pi / 2,                deg = sum_i d_i.
// From 0 to Omega the phase of det P(j w) (O(N) a frequency, FamilyTransfer::DeterminantAt) is
// followed with steps of at most Omega / (m deg), starting at 1e-6 of that from w = 0 (a long
// platoon's slowest roots sit next to the origin), grown by at most 3/2 after an accepted step
// and limited to a turn of pi / (3 m) at the last step's phase rate (a smooth phase cannot wrap
// by 2 pi unseen), each halved while its sampled change exceeds 2 pi / (3 m) (a root near the
// axis, straddled, turns the phase by about pi); m = 1, 2, 4, ... until two consecutive counts
// agree (m <= 64; `first_density` and `max_density` set the range). A step halved below 1e-13 w (a root on or within
// rounding of the axis) reports that root's frequency instead of a count.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "platoon/analysis/family_transfer.h"

namespace platoon {

struct DelayCountOptions {
  int first_density = 1;  // m of the first pass (steps of at most Omega / (m deg))
  int max_density = 64;   // the last m tried
  bool keep_track = false;  // keep (w, Delta_{0..w} arg det P) of the last pass
  // False: the first pass's whole count is taken without a second pass to confirm it (the
  // critical delay's scan and bisection, whose result is confirmed at its end).
  bool confirm = true;
  // The line Re s = shift along which the phase is followed: the roots counted are those with
  // Re s >= shift (0: the closed right half plane). On the line |e^{-s tau}| = e^{-shift tau},
  // which the high-frequency bound carries, and arg D_i turns from the line's Omega on as
  // the diagonals' factors s^2, s + p_i and 1 + h s do there.
  double shift = 0.0;
  // Throws std::invalid_argument naming the field: 1 <= first_density <= max_density <= 4096,
  // |shift| <= 1e3.
  void Validate() const;
};

struct DelayRootCount {
  std::optional<std::int64_t> unstable;  // roots with Re >= shift; absent with the reason
  std::optional<double> axis_frequency;  // a root on (or within rounding of) the axis at j w
  std::string reason;                    // why absent; empty with a count
  double omega = 0.0;                    // Omega of the exact high-frequency part
  double tail_phase = 0.0;               // sum_k Arg u_k(j Omega)
  int density = 0;                       // m of the accepted count
  std::int64_t evaluations = 0;          // det P evaluations, all passes
  std::vector<std::pair<double, double>> track;  // keep_track: the accepted pass's path
};

// The count for the member of `tf` (delayed or not; a delay-free member gives its poles). A
// member that is not retarded (order 2 with an acceleration term) is absent with the reason.
DelayRootCount CountDelayedRoots(const FamilyTransfer& tf, const DelayCountOptions& options = {});

}  // namespace platoon
