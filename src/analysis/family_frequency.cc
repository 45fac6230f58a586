#include "platoon/analysis/family_frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "platoon/common/validation.h"

namespace platoon {

using Complex = std::complex<double>;


FamilyFrequency ComputeFamilyFrequency(const PlatoonParams& params,
                                       const FamilyFrequencyOptions& options) {
  FamilyFrequency out;
  out.omega_min = options.points > 0 ? options.omega_min : 1e-4;
  out.omega_max = options.points > 0 ? options.omega_max : 1e3;
  out.points = options.points > 0 ? options.points : 1751;
  if (options.points > 0) {
    if (!(options.omega_min > 0 && options.omega_min < options.omega_max &&
          std::isfinite(options.omega_max))) {
      ThrowInvalid("omega", fmt::format("{}:{}", options.omega_min, options.omega_max),
                   "must be 0 < LO < HI, finite");
    }
    RequireAtLeast("points", options.points, 2);
  }
  const FamilyTransfer tf(params);
  out.stability = DecideFamilyStability(params);
  if (out.stability.stable != true) {
    out.reason = out.stability.stable ? "not stable: " + out.stability.reason
                                      : "stability undecided: " + out.stability.reason;
    return out;
  }
  const std::int64_t n = params.n;
  std::vector<Complex> t;
  // |T_N| and every |Gamma_i| at one frequency.
  const auto eval = [&](double w, std::vector<double>& gamma) {
    ++out.evaluations;
    if (!tf.EvaluateAll({0.0, w}, t)) return -1.0;
    gamma.resize(static_cast<std::size_t>(n));
    for (std::int64_t i = 2; i <= n; ++i) {
      gamma[static_cast<std::size_t>(i - 1)] = std::abs(t[i - 1] / t[i - 2]);
    }
    return std::abs(t[n - 1]);
  };
  const double lo = std::log(out.omega_min), hi = std::log(out.omega_max);
  std::vector<double> grid(static_cast<std::size_t>(out.points));
  for (std::int64_t k = 0; k < out.points; ++k) {
    grid[k] = std::exp(lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(out.points - 1));
  }
  std::vector<double> gamma;
  std::vector<std::size_t> hinf_at(1, 0);
  double best = -1.0;
  std::size_t best_k = 0;
  if (n >= 2) {
    out.gamma.resize(static_cast<std::size_t>(n - 1));
    for (std::int64_t i = 2; i <= n; ++i) out.gamma[i - 2] = {i, -1.0, 0.0};
  }
  std::vector<std::size_t> gamma_k(out.gamma.size(), 0);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const double mag = eval(grid[k], gamma);
    if (mag < 0) continue;  // a pole on the axis cannot occur for a stable platoon
    if (mag > best) {
      best = mag;
      best_k = k;
    }
    for (std::size_t g = 0; g < out.gamma.size(); ++g) {
      if (gamma[g + 1] > out.gamma[g].value) {
        out.gamma[g].value = gamma[g + 1];
        out.gamma[g].frequency = grid[k];
        gamma_k[g] = k;
      }
    }
  }
  // Golden-section refinement of a grid maximum of f inside its two neighbouring intervals.
  const auto refine = [&](std::size_t k, auto&& f, double& value, double& where) {
    double a = grid[k == 0 ? 0 : k - 1], b = grid[std::min(k + 1, grid.size() - 1)];
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
    double f1 = f(x1), f2 = f(x2);
    for (int it = 0; it < 60 && b - a > 1e-12 * b; ++it) {
      if (f1 > f2) {
        b = x2; x2 = x1; f2 = f1; x1 = b - phi * (b - a); f1 = f(x1);
      } else {
        a = x1; x1 = x2; f1 = f2; x2 = a + phi * (b - a); f2 = f(x2);
      }
    }
    const double x = f1 > f2 ? x1 : x2, fx = std::max(f1, f2);
    if (fx > value) {
      value = fx;
      where = x;
    }
  };
  std::vector<double> scratch;
  out.peak_frequency = grid[best_k];
  refine(best_k, [&](double w) { return eval(w, scratch); }, best, out.peak_frequency);
  out.hinf_norm = best;
  if (!out.gamma.empty()) {
    std::size_t worst = 0;
    for (std::size_t g = 1; g < out.gamma.size(); ++g) {
      if (out.gamma[g].value > out.gamma[worst].value) worst = g;
    }
    GammaPeak& w = out.gamma[worst];
    refine(gamma_k[worst], [&](double x) {
      eval(x, scratch);
      return scratch[worst + 1];
    }, w.value, w.frequency);
    out.worst = w;
    out.string_stable = w.value <= 1.0 + 1e-9;
  }
  return out;
}

}  // namespace platoon
