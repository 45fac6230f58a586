#include "step_polynomial.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace platoon::detail {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct Tables {
  Matrix6 to_monomial;   // values -> monomial coefficients
  Matrix6 to_bernstein;  // values -> Bernstein coefficients
  std::array<double, 6> weights{};
};

const Tables& GetTables() {
  static const Tables tables = [] {
    // Inverted in long double so that the tables are correct to the last bit of a double.
    using MatrixL = Eigen::Matrix<long double, 6, 6>;
    Tables t;
    MatrixL vandermonde, bernstein;
    const long double binom[6] = {1, 5, 10, 10, 5, 1};
    for (int k = 0; k < 6; ++k) {
      const long double x = k / 5.0L;
      for (int j = 0; j < 6; ++j) {
        vandermonde(k, j) = std::pow(x, j);
        bernstein(k, j) = binom[j] * std::pow(x, j) * std::pow(1.0L - x, 5 - j);
      }
    }
    const MatrixL to_monomial = vandermonde.inverse();
    t.to_monomial = to_monomial.cast<double>();
    t.to_bernstein = bernstein.inverse().cast<double>();
    // integral of the interpolant = sum_j c_j / (j + 1)
    for (int k = 0; k < 6; ++k) {
      long double w = 0;
      for (int j = 0; j < 6; ++j) w += to_monomial(j, k) / (j + 1);
      t.weights[k] = static_cast<double>(w);
    }
    return t;
  }();
  return tables;
}

double Horner(const double* c, int degree, double x) {
  double r = c[degree];
  for (int k = degree - 1; k >= 0; --k) r = r * x + c[k];
  return r;
}

// Roots of the polynomial c (degree `degree`) in (a, b), increasing.
void Roots(const double* c, int degree, double a, double b, std::vector<double>& out) {
  while (degree > 0 && c[degree] == 0.0) --degree;
  if (degree == 0) return;
  if (degree == 1) {
    const double r = -c[0] / c[1];
    if (r > a && r < b) out.push_back(r);
    return;
  }
  double d[6];
  for (int k = 0; k < degree; ++k) d[k] = (k + 1) * c[k + 1];
  std::vector<double> points = {a};
  Roots(d, degree - 1, a, b, points);
  points.push_back(b);
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    double lo = points[k], hi = points[k + 1];
    double flo = Horner(c, degree, lo), fhi = Horner(c, degree, hi);
    if (k > 0 && flo == 0.0) {
      if (out.empty() || out.back() != lo) out.push_back(lo);
      continue;
    }
    if (flo == 0.0 || fhi == 0.0 || (flo < 0) == (fhi < 0)) continue;
    // p is monotone on [lo, hi]: bisection to the last representable midpoint.
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      const double fm = Horner(c, degree, mid);
      if (fm == 0.0) {
        lo = hi = mid;
        break;
      }
      if ((fm < 0) == (flo < 0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    out.push_back(0.5 * (lo + hi));
  }
}

}  // namespace

StepPolynomial StepPolynomial::FromNodeValues(const std::array<double, kNodes>& values) {
  const Tables& t = GetTables();
  StepPolynomial p;
  for (int j = 0; j < kNodes; ++j) {
    double s = 0;
    for (int k = 0; k < kNodes; ++k) s += t.to_monomial(j, k) * values[k];
    p.c_[j] = s;
  }
  p.c_[0] = values[0];  // exact, so a root at theta = 0 cannot drift into (0, 1)
  return p;
}

bool StepPolynomial::OneSignedFromNodeValues(const std::array<double, kNodes>& v) {
  const Tables& t = GetTables();
  // b_0 = p(0) and b_5 = p(1); only the inner coefficients need computing.
  const bool positive = v[0] >= 0 && v[5] >= 0;
  const bool negative = v[0] <= 0 && v[5] <= 0;
  if (!positive && !negative) return false;
  for (int j = 1; j < kDegree; ++j) {
    double b = 0;
    for (int k = 0; k < kNodes; ++k) b += t.to_bernstein(j, k) * v[k];
    if (positive ? b < 0 : b > 0) return false;
  }
  return true;
}

double StepPolynomial::IntegralFromNodeValues(const std::array<double, kNodes>& v) {
  const Tables& t = GetTables();
  double s = 0;
  for (int k = 0; k < kNodes; ++k) s += t.weights[k] * v[k];
  return s;
}

__attribute__((target_clones("avx2", "default"))) void StepPolynomial::AbsIntegralBatch(
    const std::array<double, kNodes>& offset, const std::array<const double*, kNodes>& nodes,
    std::int64_t begin, std::int64_t end, double* out) {
  const Tables& t = GetTables();
  double bern[4][6], w[6];
  for (int j = 0; j < 4; ++j) {
    for (int k = 0; k < 6; ++k) bern[j][k] = t.to_bernstein(j + 1, k);
  }
  for (int k = 0; k < 6; ++k) w[k] = t.weights[k];
  const double* __restrict n0 = nodes[0];
  const double* __restrict n1 = nodes[1];
  const double* __restrict n2 = nodes[2];
  const double* __restrict n3 = nodes[3];
  const double* __restrict n4 = nodes[4];
  const double* __restrict n5 = nodes[5];
  bool any_mixed = false;
  for (std::int64_t i = begin; i < end; ++i) {
    const double e0 = offset[0] - n0[i], e1 = offset[1] - n1[i], e2 = offset[2] - n2[i];
    const double e3 = offset[3] - n3[i], e4 = offset[4] - n4[i], e5 = offset[5] - n5[i];
    double lo = std::min(e0, e5), hi = std::max(e0, e5);
    for (int j = 0; j < 4; ++j) {
      const double b = bern[j][0] * e0 + bern[j][1] * e1 + bern[j][2] * e2 + bern[j][3] * e3 +
                       bern[j][4] * e4 + bern[j][5] * e5;
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
    const double integral = w[0] * e0 + w[1] * e1 + w[2] * e2 + w[3] * e3 + w[4] * e4 + w[5] * e5;
    const bool mixed = lo < 0 && hi > 0;
    any_mixed |= mixed;
    // NaN marks the polynomials whose sign changes, handled below.
    out[i] = mixed ? std::numeric_limits<double>::quiet_NaN() : std::abs(integral);
  }
  if (!any_mixed) return;
  for (std::int64_t i = begin; i < end; ++i) {
    if (!std::isnan(out[i])) continue;
    std::array<double, kNodes> v;
    for (int k = 0; k < kNodes; ++k) v[k] = offset[k] - nodes[k][i];
    out[i] = FromNodeValues(v).AbsIntegral(0.0, 1.0);
  }
}

double StepPolynomial::operator()(double theta) const { return Horner(c_.data(), degree_, theta); }

std::vector<double> StepPolynomial::RootsIn(double a, double b) const {
  std::vector<double> roots;
  Roots(c_.data(), degree_, a, b, roots);
  return roots;
}

double StepPolynomial::AbsIntegral(double a, double b) const {
  std::array<double, kNodes + 1> antiderivative{};
  for (int k = 0; k < kNodes; ++k) antiderivative[k + 1] = c_[k] / (k + 1);
  const auto prim = [&](double x) { return Horner(antiderivative.data(), kNodes, x); };
  double total = 0, left = a, p_left = prim(a);
  for (double r : RootsIn(a, b)) {
    const double p_r = prim(r);
    total += std::abs(p_r - p_left);
    left = r;
    p_left = p_r;
  }
  (void)left;
  return total + std::abs(prim(b) - p_left);
}

double StepPolynomial::MaxAbs(double a, double b) const {
  double d[kNodes];
  for (int k = 0; k < kDegree; ++k) d[k] = (k + 1) * c_[k + 1];
  std::vector<double> critical;
  Roots(d, kDegree - 1, a, b, critical);
  double best = std::max(std::abs((*this)(a)), std::abs((*this)(b)));
  for (double x : critical) best = std::max(best, std::abs((*this)(x)));
  return best;
}

}  // namespace platoon::detail
