// The rational method's constants: gamma from the Laguerre polynomial's root, the c_j from the
// order conditions and the error constant C_7, derived once in extended precision.

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <utility>

#include "platoon/simulation/rational_integrator.h"
#include "rational_constants.h"

namespace platoon {
namespace {

using rational_detail::Binomial;
using rational_detail::kPoles;

// L_n(x) and L_n'(x) by the three-term recurrence (k+1) L_{k+1} = (2k+1-x) L_k - k L_{k-1}
// and x L_n' = n (L_n - L_{n-1}).
std::pair<long double, long double> Laguerre(int n, long double x) {
  long double prev = 1.0L, cur = 1.0L - x;
  for (int k = 1; k < n; ++k) {
    const long double next = ((2 * k + 1 - x) * cur - k * prev) / (k + 1);
    prev = cur;
    cur = next;
  }
  return {cur, n * (cur - prev) / x};
}

long double Factorial(int n) {
  long double r = 1.0L;
  for (int i = 2; i <= n; ++i) r *= i;
  return r;
}

// Order conditions: with w = 1/(1 - gamma z) = sum_k gamma^k z^k, w^j has the Taylor
// coefficients binom(j+k-1, k) gamma^k, so R(z) = e^z + O(z^6) is the 6x6 linear system
// sum_j c_j binom(j+k-1, k) gamma^k = 1/k!, k = 0..5; gamma = 1/x_3 also cancels z^6.
RationalMethod Derive() {
  RationalMethod method;
  long double x = 3.0L;  // the third root of L_6 is 2.9927...
  for (int it = 0; it < 100; ++it) {
    const auto [value, slope] = Laguerre(kPoles, x);
    const long double dx = value / slope;
    x -= dx;
    if (std::abs(dx) < 1e-18L * x) break;
  }
  const long double gamma = 1.0L / x;
  using Matrix = Eigen::Matrix<long double, kPoles, kPoles>;
  using Vector = Eigen::Matrix<long double, kPoles, 1>;
  Matrix a;
  Vector rhs;
  for (int k = 0; k < kPoles; ++k) {
    for (int j = 1; j <= kPoles; ++j) a(k, j - 1) = Binomial(j + k - 1, k) * std::pow(gamma, k);
    rhs(k) = 1.0L / Factorial(k);
  }
  const Vector c = a.partialPivLu().solve(rhs);
  long double c7 = -1.0L / Factorial(kPoles + 1);
  for (int j = 1; j <= kPoles; ++j) {
    c7 += c(j - 1) * Binomial(j + kPoles, kPoles + 1) * std::pow(gamma, kPoles + 1);
  }
  method.gamma = static_cast<double>(gamma);
  for (int j = 0; j < kPoles; ++j) method.c[j] = static_cast<double>(c(j));
  method.error_constant = static_cast<double>(c7);
  return method;
}

}  // namespace

const RationalMethod& RationalMethod::Get() {
  static const RationalMethod method = [] {
    RationalMethod m = Derive();
    const double kappa = m.error_constant / std::pow(m.gamma, kPoles + 1);
    for (int j = 0; j <= kPoles + 1; ++j) {
      m.error_weights[static_cast<std::size_t>(j)] =
          kappa * static_cast<double>(rational_detail::Binomial(kPoles + 1, j)) *
          ((kPoles + 1 - j) % 2 == 0 ? 1.0 : -1.0);
    }
    return m;
  }();
  return method;
}

std::complex<double> RationalMethod::Stability(std::complex<double> z) const {
  const std::complex<double> w = 1.0 / (1.0 - gamma * z);
  std::complex<double> sum = 0.0, power = 1.0;
  for (int j = 0; j < kPoles; ++j) {
    power *= w;
    sum += c[j] * power;
  }
  return sum;
}

}  // namespace platoon
