#include "platoon/analysis/unwrapped_phase.h"

#include <cmath>
#include <numbers>

namespace platoon {
namespace {

constexpr double kPi = std::numbers::pi;

// The change of arg G from omega a (phase arg_a) to b (phase arg_b), both principal.
double Turn(const TransferFunction& tf, std::int64_t vehicle, double a, double arg_a, double b,
            double arg_b, int depth) {
  const double m = std::sqrt(a * b);
  const double arg_m = tf.Log(m, vehicle).imag();
  const double first = std::remainder(arg_m - arg_a, 2 * kPi);
  const double second = std::remainder(arg_b - arg_m, 2 * kPi);
  if ((std::abs(first) <= kPi / 4 && std::abs(second) <= kPi / 4) || depth >= 40 ||
      !(a < m && m < b)) {
    return first + second;
  }
  return Turn(tf, vehicle, a, arg_a, m, arg_m, depth + 1) +
         Turn(tf, vehicle, m, arg_m, b, arg_b, depth + 1);
}

}  // namespace

std::vector<double> UnwrappedPhaseDegrees(const TransferFunction& tf, std::int64_t vehicle,
                                          const std::vector<double>& omega,
                                          const std::vector<double>& principal) {
  const bool given = principal.size() == omega.size();
  std::vector<double> out;
  out.reserve(omega.size());
  double phase = 0.0, last_arg = 0.0;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const double arg = given ? principal[k] * kPi / 180.0 : tf.Log(omega[k], vehicle).imag();
    phase = k == 0 ? arg : phase + Turn(tf, vehicle, omega[k - 1], last_arg, omega[k], arg, 0);
    last_arg = arg;
    out.push_back(phase * 180.0 / kPi);
  }
  return out;
}

}  // namespace platoon
