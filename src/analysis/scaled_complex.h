#pragma once
// Internal to the frequency files of the analysis layer (analysis/frequency.h; the list is in
// frequency.cc): the complex type and constants they share, and complex numbers as m 2^e.

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>

namespace platoon::frequency_detail {

using cd = std::complex<double>;
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kLn2 = std::numbers::ln2;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// The largest component's magnitude: a cheap size for scaling decisions.
inline double Size(cd z) { return std::max(std::abs(z.real()), std::abs(z.imag())); }
inline cd Ldexp(cd z, std::int64_t k) {
  const int e = static_cast<int>(std::clamp<std::int64_t>(k, -4000, 4000));
  return {std::ldexp(z.real(), e), std::ldexp(z.imag(), e)};
}
// Principal value of an angle, in (-pi, pi].
inline double Principal(double a) { return std::remainder(a, 2.0 * kPi); }

// A complex number m 2^e with |m| of order one (or m = 0): the continuants of P(s) grow like
// |s|^(3N) and the norms of asymmetric platoons like e^(r N), far beyond the double range.
struct Scaled {
  cd m = 0.0;
  std::int64_t e = 0;
};

inline Scaled Normalized(cd m, std::int64_t e) {
  const double size = Size(m);
  if (size == 0.0 || !std::isfinite(size)) return {m, e};
  int k = 0;
  std::frexp(size, &k);
  return {Ldexp(m, -k), e + k};
}
inline Scaled Mul(const Scaled& a, const Scaled& b) { return Normalized(a.m * b.m, a.e + b.e); }
inline Scaled Div(const Scaled& a, const Scaled& b) { return Normalized(a.m / b.m, a.e - b.e); }
inline Scaled Add(const Scaled& a, const Scaled& b) {
  if (a.m == 0.0) return b;
  if (b.m == 0.0) return a;
  if (a.e >= b.e) return Normalized(a.m + Ldexp(b.m, b.e - a.e), a.e);
  return Normalized(Ldexp(a.m, a.e - b.e) + b.m, b.e);
}
inline Scaled Neg(const Scaled& a) { return {-a.m, a.e}; }

// Rescales a group of recurrence values sharing one exponent so that the largest stays near 1
// (exact: powers of two). Called after every row; the test is a few comparisons.
template <std::size_t K>
inline void Rescale(std::array<cd*, K> values, std::int64_t& exponent) {
  double size = 0.0;
  for (cd* v : values) size = std::max(size, Size(*v));
  if (size > 0x1p300 || (size < 0x1p-300 && size > 0.0)) {
    int k = 0;
    std::frexp(size, &k);
    for (cd* v : values) *v = Ldexp(*v, -k);
    exponent += k;
  }
}

}  // namespace platoon::frequency_detail
