#pragma once
// Internal: a polynomial of degree <= 5 on theta in [0, 1], the continuous extension of one
// Dormand-Prince step, built from its values at theta = k/5, k = 0..5.

#include <array>
#include <cstdint>
#include <vector>

namespace platoon::detail {

class StepPolynomial {
 public:
  static constexpr int kDegree = 5;
  static constexpr int kNodes = kDegree + 1;

  // Exact interpolation of the six values at theta = 0, 1/5, ..., 1.
  static StepPolynomial FromNodeValues(const std::array<double, kNodes>& values);

  // True when p keeps one sign on [0, 1]: all Bernstein coefficients of that sign (the
  // polynomial lies in their convex hull), so |p| integrates without a root search.
  static bool OneSignedFromNodeValues(const std::array<double, kNodes>& values);
  // Exact integral of p over [0, 1] from the node values (6-point closed Newton-Cotes, exact
  // for degree 5).
  static double IntegralFromNodeValues(const std::array<double, kNodes>& values);

  // For i in [begin, end): out[i] = integral_0^1 |p_i|, where p_i has the node values
  // offset[k] - nodes[k][i]. The one-signed case (almost every call) is a branch-free,
  // vectorized pass; the rest falls back to AbsIntegral.
  static void AbsIntegralBatch(const std::array<double, kNodes>& offset,
                               const std::array<const double*, kNodes>& nodes, std::int64_t begin,
                               std::int64_t end, double* out);

  double operator()(double theta) const;
  // Real roots in the open interval (a, b), increasing, found between consecutive critical
  // points (roots of p', recursively), where p is monotone and bisection cannot miss a root.
  std::vector<double> RootsIn(double a, double b) const;
  // integral_a^b |p(theta)| d theta, exact up to rounding: split at the roots.
  double AbsIntegral(double a, double b) const;
  // max over [a, b] of |p|, attained at an end or a critical point.
  double MaxAbs(double a, double b) const;

 private:
  std::array<double, kNodes> c_{};  // monomial coefficients, c_[k] theta^k
  int degree_ = kDegree;
};

}  // namespace platoon::detail
