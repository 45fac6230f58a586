#pragma once
// Internal to the simulation layer: what the rational method's pieces share of its constants
// (RationalMethod in rational_integrator.h, derived in rational_constants.cc).

#include "platoon/simulation/rational_integrator.h"

namespace platoon::rational_detail {

inline constexpr int kPoles = RationalMethod::kPoles;

// binom(n, k) in extended precision (the order conditions, the error estimate's weights).
inline long double Binomial(int n, int k) {
  long double r = 1.0L;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

}  // namespace platoon::rational_detail
