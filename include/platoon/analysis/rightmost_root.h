#pragma once
// The rightmost pole of the path platoon in O(N) work per count: the spectral abscissa
// alpha = max Re s over the zeros of det P(s) (the eigenvalues of the follower block of
// eq. overallSystemPath), without the dense spectrum.

#include <complex>
#include <cstdint>
#include <optional>
#include <string>

#include "platoon/model/platoon_params.h"

namespace platoon {

struct RightmostRootOptions {
  // Bisection of alpha until the bracket is below rtol |alpha| (and 1e-14 R absolutely, R the
  // pole bound of TransferFunction::PoleBound).
  double rtol = 1e-6;
  int max_counts = 80;  // argument-principle counts at most
  // Per-vehicle parameters: each count costs O(order N^2) (about 0.2 s at N = 200 on the 2-core
  // machine, some 16 of them in all); above this order N^2 the estimate is not made (reason).
  double per_vehicle_work_limit = 1.2e5;
  // rtol in [1e-12, 0.1]; max_counts in [4, 1000]; per_vehicle_work_limit in [0, 5e7]. Throws
  // "<field> = <value> is invalid: ...".
  void Validate() const;
};

struct RightmostRoot {
  // alpha lies in [lower, upper]: some zero has Re s >= lower, none has Re s >= upper (each end
  // by the argument principle on the line Re s = end). Absent with `reason` when a count stayed
  // undecided or the work limit of per-vehicle parameters applies.
  std::optional<double> lower, upper;
  // The rightmost zero itself (Im >= 0) by Newton's method on det P from the fastest turn of
  // the phase along the line Re s = lower (where that zero is the nearest to the line), kept
  // only when it lands in [lower, upper] to within the bracket's width; absent otherwise, and
  // then real_part is the bracket's midpoint.
  std::optional<std::complex<double>> root;
  std::optional<double> real_part;  // the estimate of alpha: root's real part, or the midpoint
  int counts = 0;                   // argument-principle counts made
  std::int64_t evaluations = 0;     // determinant evaluations of those counts and of Newton
  std::string reason;               // why absent (empty when real_part is present)
};

// The spectral abscissa of the path's followers (topology path; the paper's member of the model
// family: orders 2 and 3, per-vehicle parameters, leader coupling) by bisection on the shift
// sigma of the argument-principle count of the zeros of det P with Re s >= sigma
// (DecideFrequencyStability's count, frequency.h, on the line s = sigma + j omega). The
// bracket starts from [mean Re, 0] for a stable platoon (mean Re = -sum a_i / (3N) for order 3,
// -trace(Gv Lv) / (2N) for order 2, a lower bound of alpha) and from [0, R] otherwise, and is
// halved geometrically while its ends differ by more than a factor 2, then arithmetically.
// Identical vehicles: each count is O(sqrt N) closed-form steps plus the steps near the line's
// nearest zeros, so the whole is O(N) or better; per-vehicle parameters: O(N^2) per count,
// not made above options.per_vehicle_work_limit (absent with the reason). Throws std::invalid_argument for the
// ring and the family members other than the paper's (the reason of the applicability rule).
RightmostRoot EstimateRightmostRoot(const PlatoonParams& params,
                                    const RightmostRootOptions& options = {});

}  // namespace platoon
