#pragma once
// Stability of the ring (eq. overallSystemCircle), per-vehicle parameters included: every pole
// other than the mean motion's in the open left half plane.

#include "platoon/analysis/frequency.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

// The poles of the ring with the vehicles of `params` (params.topology is ignored: this is
// always the ring; vehicle 0 takes the scalars). The ring's rows have zero sums, so its
// mean motion z_i = z for all i is a mode: P(s) 1 = (alpha_i(s))_i with alpha_i = s^2 (s + a_i)
// (order 3) or s^2, and det P(s) holds the factor s^2 (and s + a when every friction is a).
// Those poles, 0, 0 (and -a), are not seen by the spacing errors and are left out.
//
// Identical vehicles: the exact circular symbol, the roots of the cubics (quadratics) of the
// modes m = 1..N (CircularMaxReal, eq. chareqNoPlug); basis kCircularModes, max_real set.
//
// Per-vehicle parameters: the argument principle (DecideFrequencyStability's method, basis
// kArgument) on the reduced determinant D(s) = det P(s) / (s^2 c(s)), c = s + a for equal
// frictions (order 3), else 1, a monic polynomial of degree order (N + 1) - 2 - [c = s + a].
// D comes from the cyclic continuant without cancellation: with the structured transfer
// matrices M_k = [[alpha_k - sup_k, -sub_k], [alpha_k, -sub_k]] of row k (sub_k, sup_k the
// entries of P towards vehicles k - 1 and k + 1, the ring's corners included), U_k = M_k at
// alpha = 0 and E = [[1, 0], [1, 0]],
//   det P = tr(M_N ... M_0) + (-1)^N (prod sub_k + prod sup_k) = tr(M_N ... M_0 - U_N ... U_0),
// and the difference Delta_k = M_k Delta_{k-1} + alpha_k E U_{k-1} ... U_0 is linear in the
// alphas, so D = tr of the same recurrence with alpha_k / (s^2 c) in place of alpha_k (exact
// at s = 0, where det P vanishes). O(N) per frequency, O(N^2) in all; as for the path
// (StabilityMethod::kAuto), order N^2 > 5e7 leaves the verdict undecided with the reason.
//
// Throws std::invalid_argument for invalid parameters and for members of the model family
// other than the paper's (the ring is defined for the paper's member only).
StabilityVerdict DecideRingStability(const PlatoonParams& params);

}  // namespace platoon
