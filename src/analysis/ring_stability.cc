#include "platoon/analysis/ring_stability.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "phase_tracker.h"
#include "platoon/analysis/applicability.h"
#include "platoon/analysis/circular_spectrum.h"
#include "platoon/model/coupling.h"
#include "scaled_complex.h"
#include "transfer_rows.h"

namespace platoon {

using namespace frequency_detail;

namespace {

// The exact circular symbol: the roots of every non-trivial mode.
StabilityVerdict CircularModesVerdict(const PlatoonParams& params) {
  StabilityVerdict v;
  v.method = StabilityBasis::kCircularModes;
  const double max_real = CircularMaxReal(params);
  v.max_real = max_real;
  std::int64_t count = 0;
  for (const CircularMode& mode : CircularSpectrum(params)) {
    if (mode.m == 0) continue;
    for (int r = 0; r < params.order; ++r) {
      const cd nu = mode.nu[static_cast<std::size_t>(r)];
      count += nu.real() >= 0.0 ? 1 : 0;
      if (nu.imag() > 0 && -nu.real() < 1e-3 * nu.imag()) {
        v.near_axis_poles.push_back({nu.imag(), std::max(-nu.real(), 1e-16 * nu.imag())});
      }
    }
  }
  v.unstable_poles = count;
  v.stable = max_real < 0.0;
  if (!*v.stable) {
    v.reason = fmt::format(
        "{} roots of the non-trivial circular modes have Re >= 0 (max Re = {:.6g}, eq. "
        "chareqNoPlug)",
        count, max_real);
  }
  return v;
}

// D(j omega) = det P / (s^2 c) of the ring (see DecideRingStability) as m 2^e.
class ReducedRingDeterminant {
 public:
  ReducedRingDeterminant(const PlatoonParams& params, bool divide_friction)
      : rows_(AssembleTransferRows(Coupling(params))),
        order_(params.order),
        divide_friction_(divide_friction) {}

  cd operator()(double omega, std::int64_t* exponent) const {
    const cd s(0.0, omega);
    // Delta (full) and Q = U_k ... U_0 (upper triangular), sharing one exponent.
    cd d00 = 0.0, d01 = 0.0, d10 = 0.0, d11 = 0.0;
    cd q00 = 1.0, q01 = 0.0, q11 = 1.0;
    std::int64_t e = 0;
    for (std::size_t k = 0; k < rows_.friction.size(); ++k) {
      const RowAt row = RowOf(rows_, order_, k, s);
      const cd alpha = row.alpha, sub = row.sub, sup = row.sup;
      // alpha_k / (s^2 c): s + a_k, or 1 where c = s + a (order 3) or order 2.
      const cd c = order_ == 3 && !divide_friction_ ? s + rows_.friction[k] : cd(1.0);
      // Delta <- M Delta + c E Q, M = [[alpha - sup, -sub], [alpha, -sub]].
      const cd n00 = (alpha - sup) * d00 - sub * d10 + c * q00;
      const cd n01 = (alpha - sup) * d01 - sub * d11 + c * q01;
      const cd n10 = alpha * d00 - sub * d10 + c * q00;
      const cd n11 = alpha * d01 - sub * d11 + c * q01;
      d00 = n00, d01 = n01, d10 = n10, d11 = n11;
      // Q <- U Q, U = [[-sup, -sub], [0, -sub]].
      q01 = -sup * q01 - sub * q11;
      q00 = -sup * q00;
      q11 = -sub * q11;
      Rescale<7>({&d00, &d01, &d10, &d11, &q00, &q01, &q11}, e);
    }
    const Scaled d = Normalized(d00 + d11, e);
    *exponent = d.e;
    return d.m;
  }

  double pole_bound() const { return PoleBoundOf(rows_, order_); }

 private:
  TransferFunction::Rows rows_;
  int order_;
  bool divide_friction_;
};

}  // namespace

StabilityVerdict DecideRingStability(const PlatoonParams& params) {
  RequireApplies(PaperMemberApplies(params), "the ring's stability");
  PlatoonParams ring = params;
  ring.topology = Topology::kCircular;
  ring.Validate();
  if (ring.identical()) return CircularModesVerdict(ring);

  const std::int64_t blocks = static_cast<std::int64_t>(ring.order) * ring.vehicles();
  const double work = static_cast<double>(blocks) * static_cast<double>(ring.vehicles());
  if (work > kArgumentWorkLimit) {
    return TooCostlyToCount(work, "a ring with per-vehicle parameters", "order (N + 1)^2", "");
  }
  bool equal_friction = true;
  for (std::int64_t i = 0; i <= ring.n; ++i) {
    equal_friction = equal_friction && ring.Vehicle(i).friction == ring.friction;
  }
  const bool divide_friction = ring.order == 3 && equal_friction;
  const ReducedRingDeterminant determinant(ring, divide_friction);
  PhaseProblem problem;
  problem.degree = blocks - (divide_friction ? 3 : 2);
  problem.pole_bound = determinant.pole_bound();
  problem.determinant = [&determinant](double omega, std::int64_t* e) {
    return determinant(omega, e);
  };
  problem.poles_of = divide_friction ? "the ring (all but its mean motion's 0, 0, -a)"
                                     : "the ring (all but its mean motion's double pole at 0)";
  problem.zero_at_origin =
      "D(0) = 0: a pole at s = 0 beyond the ring's mean motion (det P / s^2 vanishes at 0)";
  return CountByArgument(problem);
}

}  // namespace platoon
