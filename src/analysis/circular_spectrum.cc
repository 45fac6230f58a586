#include "platoon/analysis/circular_spectrum.h"

#include "platoon/analysis/applicability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace platoon {
namespace {

using Complex = std::complex<double>;

// lambda_v, lambda_x scaled by the gains for mode m of N+1.
struct ModeCoefficients {
  double phi;
  Complex lv, lx;
};

ModeCoefficients Coefficients(const PlatoonParams& p, std::int64_t m) {
  const std::int64_t size = p.vehicles();
  const double two_pi = 2.0 * std::numbers::pi;
  const double phi = two_pi * static_cast<double>(m) / static_cast<double>(size);
  // The upper half of the modes is evaluated at the equivalent angle phi - 2 pi in (-pi, 0):
  // sin and cos of a small angle are exact to rounding, those of 2 pi - small are not.
  const double reduced =
      2 * m > size ? two_pi * static_cast<double>(m - size) / static_cast<double>(size) : phi;
  return {phi, LaplacianEigenvalue(p.gv, p.rho_v, reduced),
          LaplacianEigenvalue(p.gx, p.rho_x, reduced)};
}

std::array<Complex, 3> ModeRoots(const PlatoonParams& p, const ModeCoefficients& c) {
  return p.order == 3 ? CubicRoots(p.friction, c.lv, c.lx) : QuadraticRoots(c.lv, c.lx);
}

}  // namespace

std::vector<CircularMode> CircularSpectrum(const PlatoonParams& params) {
  params.Validate();
  RequireApplies(CircularSpectrumApplies(params), "the circular spectrum");
  std::vector<CircularMode> modes;
  modes.reserve(static_cast<std::size_t>(params.vehicles()));
  for (std::int64_t m = 0; m <= params.n; ++m) {
    const ModeCoefficients c = Coefficients(params, m);
    modes.push_back({m, c.phi, ModeRoots(params, c)});
  }
  return modes;
}

double CircularMaxReal(const PlatoonParams& params) {
  params.Validate();
  RequireApplies(CircularSpectrumApplies(params), "the circular spectrum");
  // Modes m and N+1-m have complex conjugate coefficients (a is real), hence conjugate roots
  // with the same real parts: half the modes suffice.
  const std::int64_t last = params.vehicles() / 2;
  const int roots = params.order == 3 ? 3 : 2;
  double max_real = -std::numeric_limits<double>::infinity();
  for (std::int64_t m = 1; m <= last; ++m) {
    const std::array<Complex, 3> nu = ModeRoots(params, Coefficients(params, m));
    for (int k = 0; k < roots; ++k) max_real = std::max(max_real, nu[k].real());
  }
  return max_real;
}

}  // namespace platoon
