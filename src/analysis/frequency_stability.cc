#include "platoon/analysis/frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "phase_tracker.h"
#include "platoon/analysis/ring_stability.h"
#include "platoon/analysis/stability.h"
#include "scaled_complex.h"

namespace platoon {

// The shared helpers (scaled_complex.h, transfer_rows.h), as if declared here.
using namespace frequency_detail;

// ---------------------------------------------------------------------------------------------
// Stability

namespace {

// The path's det P(j omega) by the continuant, and by the closed form where the vehicles are
// identical.
StabilityVerdict PathByArgument(const TransferFunction& tf) {
  PhaseProblem problem;
  problem.degree = static_cast<std::int64_t>(tf.params().order) * tf.params().n;
  problem.pole_bound = tf.PoleBound();
  problem.determinant = [&tf](double omega, std::int64_t* e) {
    return tf.PathDeterminant(cd(0.0, omega), e);
  };
  problem.closed_form = &tf;
  problem.poles_of = "the path platoon";
  problem.zero_at_origin = "det P(0) = 0: a pole at s = 0";
  return CountByArgument(problem);
}

StabilityVerdict DensePathStability(const PlatoonParams& params, std::int64_t cap) {
  StabilityVerdict v;
  v.method = StabilityBasis::kDense;
  if (params.n > cap) {
    v.reason = fmt::format("N = {} exceeds dense_cap = {} for the dense spectrum", params.n, cap);
    return v;
  }
  const PathSpectrum spectrum = ComputePathSpectrum(params, cap);
  v.max_real = spectrum.max_real;
  std::int64_t count = 0;
  for (const cd& e : spectrum.eigenvalues) {
    v.first_turn = v.first_turn == 0.0 ? std::abs(e) : std::min(v.first_turn, std::abs(e));
    count += e.real() >= 0.0 ? 1 : 0;
    if (e.imag() > 0 && -e.real() < 1e-3 * e.imag()) {
      v.near_axis_poles.push_back({e.imag(), std::max(-e.real(), 1e-16 * e.imag())});
    }
  }
  v.unstable_poles = count;
  v.stable = count == 0;
  if (count > 0) {
    v.reason = fmt::format("{} eigenvalues of the path system have Re >= 0 (max Re = {:.6g})",
                           count, spectrum.max_real);
  }
  return v;
}

}  // namespace

StabilityVerdict DecideFrequencyStability(const PlatoonParams& params, const FrequencyInput& input,
                                          FrequencyOutput output, const FrequencyOptions& options) {
  options.Validate();
  const TransferFunction tf(params, input, output);
  if (tf.ring()) {
    StabilityVerdict v = DecideRingStability(params);
    if (v.stable.value_or(false) && output == FrequencyOutput::kPosition) {
      v.stable = false;
      v.unstable_poles = 1;
      v.reason =
          "the ring's mean motion (mode m = 0) has a pole at s = 0 in the position response "
          "(use the error or gap output)";
    }
    return v;
  }
  switch (options.stability) {
    case StabilityMethod::kDense:
      return DensePathStability(params, options.dense_cap);
    case StabilityMethod::kArgument:
      return PathByArgument(tf);
    case StabilityMethod::kAuto:
      break;
  }
  const double work = static_cast<double>(params.order) * static_cast<double>(params.n) *
                      static_cast<double>(params.n);
  if (!tf.uniform() && work > kArgumentWorkLimit) {
    return TooCostlyToCount(work, "per-vehicle parameters", "order N^2",
                            "; ask for the method explicitly");
  }
  return PathByArgument(tf);
}

}  // namespace platoon
