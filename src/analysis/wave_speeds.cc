#include "platoon/analysis/wave_speeds.h"

#include <cmath>
#include <limits>

namespace platoon {

WaveSpeeds SignalVelocities(const PlatoonParams& p) {
  p.Validate();
  RequireApplies(SignalVelocitiesApply(p), "eq. velc (signal velocities)");
  WaveSpeeds w;
  w.beta_v = 1.0 - 2.0 * p.rho_v;
  const double gb = p.gv * w.beta_v;
  const double disc = gb * gb + 2.0 * p.friction * p.gx;
  const double root = std::sqrt(disc);
  w.c_plus = (gb + root) / (2.0 * p.friction);
  // c+ c- = -gx / (2a): the product form avoids cancellation when gb ~ -root.
  w.c_minus = -p.gx / (2.0 * p.friction) / w.c_plus;
  if (!std::isfinite(w.c_minus)) w.c_minus = (gb - root) / (2.0 * p.friction);
  return w;
}

double Jhat(const PlatoonParams& p) {
  const double beta_v = 1.0 - 2.0 * p.rho_v;
  const double gb = p.gv * beta_v;
  if (gb == 0.0) return std::numeric_limits<double>::infinity();
  return 2.0 * p.friction * std::sqrt(1.0 / (p.gx * p.gx) + 2.0 * p.friction / (gb * gb * p.gx));
}

TransientPrediction PredictTransient(const PlatoonParams& p) {
  const WaveSpeeds w = SignalVelocities(p);
  TransientPrediction t;
  const double n = static_cast<double>(p.n);
  t.c_plus = w.c_plus;
  t.c_minus = w.c_minus;
  t.first_amplitude = n / std::abs(w.c_plus);
  t.amplitude_ratio = std::abs(w.c_minus) / std::abs(w.c_plus);
  t.half_period = n * (1.0 / std::abs(w.c_plus) + 1.0 / std::abs(w.c_minus));
  t.jhat = Jhat(p);
  t.total_abs_error = t.jhat / 12.0 * n * (n + 1.0) * (4.0 * n - 1.0);
  return t;
}

}  // namespace platoon
