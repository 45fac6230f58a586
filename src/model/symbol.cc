#include "platoon/model/symbol.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace platoon {
namespace {

using Complex = std::complex<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// |re| + |im|: within a factor sqrt(2) of the modulus, and a fraction of the cost of
// std::abs (hypot), which dominated the run time when used for the comparisons below.
double Size(Complex z) { return std::abs(z.real()) + std::abs(z.imag()); }

// nu^3 + a nu^2 + lv nu + lx and its derivative, by Horner's rule.
struct Cubic {
  double a;
  Complex lv, lx;
  Complex Value(Complex nu) const { return ((nu + a) * nu + lv) * nu + lx; }
  Complex Slope(Complex nu) const { return (3.0 * nu + 2.0 * a) * nu + lv; }
};

struct Quadratic {
  Complex b, c;  // nu^2 + b nu + c
  Complex Value(Complex nu) const { return (nu + b) * nu + c; }
  Complex Slope(Complex nu) const { return 2.0 * nu + b; }
};

// Newton's method from a close start. A step is kept only while it lowers |p|, so a root at
// rounding level is left alone instead of wandering, and a start near a cluster cannot be
// thrown far away.
template <typename Poly>
Complex Polish(const Poly& poly, Complex nu) {
  Complex value = poly.Value(nu);
  for (int iter = 0; iter < 6 && value != 0.0; ++iter) {
    const Complex slope = poly.Slope(nu);
    if (slope == 0.0) break;
    const Complex next = nu - value / slope;
    const Complex next_value = poly.Value(next);
    if (!(Size(next_value) < Size(value))) break;
    nu = next;
    value = next_value;
  }
  return nu;
}

// Roots of nu^2 + b nu + c. The root of larger modulus -(b ± sqrt(b^2 - 4c))/2 takes the sign
// that adds the two terms; the other is c / q (Vieta), so neither suffers cancellation.
std::array<Complex, 2> StableQuadraticRoots(Complex b, Complex c) {
  const Complex sq = std::sqrt(b * b - 4.0 * c);
  const Complex q = (std::real(std::conj(b) * sq) >= 0.0) ? -0.5 * (b + sq) : -0.5 * (b - sq);
  if (q == 0.0) return {Complex(0.0), Complex(0.0)};
  return {q, c / q};
}

// Cube root on the principal branch (std::pow(w, 1/3) goes through log/exp; this is the same
// branch with one cbrt and one polar).
Complex CubeRoot(Complex w) { return std::polar(std::cbrt(std::abs(w)), std::arg(w) / 3.0); }

bool RootOrder(Complex x, Complex y) {
  if (x.real() != y.real()) return x.real() > y.real();
  return x.imag() > y.imag();
}

// The root of largest modulus of the cubic from Cardano's formula, polished.
Complex LargestRoot(const Cubic& cubic) {
  const double a = cubic.a;
  // nu = t - a/3 gives t^3 + p t + q = 0.
  const Complex p = cubic.lv - a * a / 3.0;
  const Complex q = 2.0 * a * a * a / 27.0 - a * cubic.lv / 3.0 + cubic.lx;
  const Complex s = std::sqrt(0.25 * q * q + p * p * p / 27.0);
  // Of -q/2 ± s take the one of larger modulus: the other may be a cancellation.
  const Complex w1 = -0.5 * q + s;
  const Complex w2 = -0.5 * q - s;
  const Complex w = Size(w1) >= Size(w2) ? w1 : w2;
  Complex best(-a / 3.0);  // p = q = 0: triple root t = 0
  if (w != 0.0) {
    const Complex u = CubeRoot(w);
    const Complex omega(-0.5, std::sqrt(3.0) / 2.0);
    Complex uk = u;
    double best_abs = -1.0;
    for (int k = 0; k < 3; ++k, uk *= omega) {
      const Complex nu = uk - p / (3.0 * uk) - a / 3.0;
      if (Size(nu) > best_abs) {
        best_abs = Size(nu);
        best = nu;
      }
    }
  }
  return Polish(cubic, best);
}

std::array<Complex, 3> SortedQuadraticRoots(Complex lv, Complex lx) {
  const Quadratic quad{lv, lx};
  const std::array<Complex, 2> r = StableQuadraticRoots(lv, lx);
  std::array<Complex, 3> nu = {Polish(quad, r[0]), Polish(quad, r[1]), Complex(kNaN, kNaN)};
  std::sort(nu.begin(), nu.begin() + 2, RootOrder);
  return nu;
}

}  // namespace

std::complex<double> LaplacianEigenvalue(double gain, double rho, double phi) {
  const double half_sin = std::sin(0.5 * phi);
  return gain * Complex(2.0 * half_sin * half_sin, (1.0 - 2.0 * rho) * std::sin(phi));
}

std::array<std::complex<double>, 3> CubicRoots(double a, std::complex<double> lv,
                                               std::complex<double> lx) {
  const Cubic cubic{a, lv, lx};
  const Complex r1 = LargestRoot(cubic);
  if (r1 == 0.0) return {Complex(0.0), Complex(0.0), Complex(0.0)};  // largest is 0: all are
  // Deflation: the cubic is (nu - r1)(nu^2 + e1 nu + e0) with e0 = -lx / r1 and
  // e1 = a + r1 = (e0 - lv) / r1. The two forms of e1 cancel in different regimes (a + r1
  // for small phi, where r1 ~ -a and e1 is O(phi)); take the one whose terms cancel less.
  const Complex e0 = -lx / r1;
  const Complex e1_sum = a + r1;
  const Complex e1_quot = (e0 - lv) / r1;
  const double keep_sum = Size(e1_sum) / (std::abs(a) + Size(r1));
  const double keep_quot_den = Size(e0) + Size(lv);
  const double keep_quot = keep_quot_den > 0.0 ? Size(e0 - lv) / keep_quot_den : 1.0;
  const Complex e1 = keep_sum >= keep_quot ? e1_sum : e1_quot;
  const std::array<Complex, 2> rest = StableQuadraticRoots(e1, e0);
  std::array<Complex, 3> nu = {r1, Polish(cubic, rest[0]), Polish(cubic, rest[1])};
  std::sort(nu.begin(), nu.end(), RootOrder);
  return nu;
}

std::array<std::complex<double>, 3> QuadraticRoots(std::complex<double> lv,
                                                   std::complex<double> lx) {
  return SortedQuadraticRoots(lv, lx);
}

double SymbolMaxReal(const SymbolVehicle& v, int order, double phi) {
  // The leader coupling W adds W to both Laplacians' rows: W gain to each eigenvalue.
  const Complex lv = LaplacianEigenvalue(v.gv, v.rho_v, phi) + v.gv * v.leader_coupling;
  const Complex lx = LaplacianEigenvalue(v.gx, v.rho_x, phi) + v.gx * v.leader_coupling;
  if (order == 3) return CubicRoots(v.friction, lv, lx)[0].real();
  return QuadraticRoots(lv, lx)[0].real();
}

}  // namespace platoon
