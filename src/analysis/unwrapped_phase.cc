#include "platoon/analysis/unwrapped_phase.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace platoon {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kBudget = 256;  // evaluations per grid interval

// The change of arg G from omega a (phase arg_a) to b (phase arg_b), both principal.
// `budget`: the evaluations left for this grid interval; once spent the steps are taken as they
// are, so that a phase that keeps turning (near a zero or pole on the axis) cannot split every
// half down to the depth limit (2^40 evaluations).
double Turn(const TransferFunction& tf, std::int64_t vehicle, double a, double arg_a, double b,
            double arg_b, int depth, int& budget) {
  if (budget <= 0) return std::remainder(arg_b - arg_a, 2 * kPi);
  --budget;
  const double m = std::sqrt(a * b);
  const double arg_m = tf.Log(m, vehicle).imag();
  // No phase at the midpoint (G = 0 or beyond double there): the step as it is, not bisected
  // on (a NaN would compare false forever and split every half).
  if (!std::isfinite(arg_m)) return std::remainder(arg_b - arg_a, 2 * kPi);
  const double first = std::remainder(arg_m - arg_a, 2 * kPi);
  const double second = std::remainder(arg_b - arg_m, 2 * kPi);
  if ((std::abs(first) <= kPi / 4 && std::abs(second) <= kPi / 4) || depth >= 40 ||
      !(a < m && m < b)) {
    return first + second;
  }
  return Turn(tf, vehicle, a, arg_a, m, arg_m, depth + 1, budget) +
         Turn(tf, vehicle, m, arg_m, b, arg_b, depth + 1, budget);
}

}  // namespace

std::vector<double> UnwrappedPhaseDegrees(const TransferFunction& tf, std::int64_t vehicle,
                                          const std::vector<double>& omega,
                                          const std::vector<double>& principal) {
  const bool given = principal.size() == omega.size();
  std::vector<double> out;
  out.reserve(omega.size());
  double phase = 0.0, last_arg = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const double arg = given ? principal[k] * kPi / 180.0 : tf.Log(omega[k], vehicle).imag();
    if (!std::isfinite(arg)) {
      // No phase here; the next finite one starts again from its principal value.
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      last_arg = arg;
      continue;
    }
    int budget = kBudget;
    phase = !std::isfinite(last_arg)
                ? arg
                : phase + Turn(tf, vehicle, omega[k - 1], last_arg, omega[k], arg, 0, budget);
    last_arg = arg;
    out.push_back(phase * 180.0 / kPi);
  }
  return out;
}

}  // namespace platoon
