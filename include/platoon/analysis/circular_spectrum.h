#pragma once
// Spectrum of the circular system (eq. overallSystemCircle) mode by mode: the circulant
// Laplacians share the Fourier eigenvectors, so the 3(N+1) eigenvalues are the roots of one
// cubic per wave number phi = 2 pi m / (N+1) (Section 4).

#include <array>
#include <complex>
#include <cstdint>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/symbol.h"

namespace platoon {

struct CircularMode {
  std::int64_t m = 0;  // mode index, 0..N
  double phi = 0.0;    // wave number 2 pi m / (N+1)
  // Order 3: the roots of eq. chareqNoPlug in CubicRoots's order.
  // Order 2 (double integrator, M = [[0, I], [-gx Lx, -gv Lv]]): the two roots of
  // nu^2 + lv nu + lx = 0 in the same order, and NaN in nu[2].
  std::array<std::complex<double>, 3> nu{};
};

// All N+1 modes m = 0..N of the circular system with the parameters of `params`
// (params.topology is ignored: this is always the ring of eq. overallSystemCircle).
// Mode m = 0 holds the trivial eigenvalues 0, 0 (and -a for order 3).
// Throws std::invalid_argument for invalid parameters and, with the reason, for per-vehicle
// parameters (CircularSpectrumApplies: only identical vehicles have circulant Laplacians).
std::vector<CircularMode> CircularSpectrum(const PlatoonParams& params);

// max Re(nu) over the non-trivial modes m = 1..N of CircularSpectrum(params), computed
// without storing the modes. Negative iff the circular system is asymptotically stable apart
// from its trivial modes (Theorem stability-3rd-order for order 3).
double CircularMaxReal(const PlatoonParams& params);

}  // namespace platoon
