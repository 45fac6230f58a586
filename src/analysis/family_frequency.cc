#include "platoon/analysis/family_frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

#include "platoon/common/validation.h"
#include "platoon/model/family.h"

namespace platoon {

using Complex = std::complex<double>;

void FamilyFrequencyOptions::Validate() const {
  if (points == 0) return;
  if (!(omega_min > 0 && omega_min < omega_max && std::isfinite(omega_max))) {
    ThrowInvalid("omega", fmt::format("{}:{}", omega_min, omega_max), "must be 0 < LO < HI, finite");
  }
  RequireAtLeast("points", points, 2);
}

std::vector<double> FamilyFrequencyGrid(const FamilyFrequencyOptions& options) {
  options.Validate();
  const bool automatic = options.points == 0;
  const double lo = std::log(automatic ? 1e-4 : options.omega_min);
  const double hi = std::log(automatic ? 1e3 : options.omega_max);
  const std::int64_t points = automatic ? 1751 : options.points;
  std::vector<double> grid(static_cast<std::size_t>(points));
  for (std::int64_t k = 0; k < points; ++k) {
    grid[k] = std::exp(lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(points - 1));
  }
  return grid;
}

double FamilyDelaySpan(const PlatoonParams& params) {
  if (!params.delayed()) return 0.0;
  double span = 0.0;
  for (std::int64_t i = 1; i <= params.n; ++i) {
    const VehicleParams v = params.Vehicle(i);
    span = std::max(span, v.sensing_delay + v.comm_delay + v.actuation_delay);
  }
  return span;
}

std::vector<double> FamilyFrequencyGrid(const FamilyFrequencyOptions& options,
                                        const PlatoonParams& params) {
  const double tau = options.points == 0 ? FamilyDelaySpan(params) : 0.0;
  if (tau == 0.0) return FamilyFrequencyGrid(options);
  constexpr double lo = 1e-4, hi = 1e3;
  const double ratio = std::exp(std::log(hi / lo) / 1750.0);
  const double step = M_PI / (8.0 * tau);
  // Log-spaced below w_c = step / (ratio - 1), where the log step reaches `step`; linear above.
  const double w_c = step / (ratio - 1.0);
  const double estimate = w_c >= hi ? 1751.0
                                    : std::log(std::max(w_c, lo) / lo) / std::log(ratio) +
                                          (hi - std::max(w_c, lo)) / step + 2.0;
  if (estimate > static_cast<double>(kMaxDelayGridPoints)) {
    // Name the kind that holds the largest delay.
    std::string_view field = "sensing_delay";
    double largest = -1.0;
    for (std::int64_t i = 1; i <= params.n; ++i) {
      const VehicleParams v = params.Vehicle(i);
      for (const auto& [name, value] : {std::pair<std::string_view, double>{"sensing_delay", v.sensing_delay},
                                        {"comm_delay", v.comm_delay},
                                        {"actuation_delay", v.actuation_delay}}) {
        if (value > largest) {
          largest = value;
          field = name;
        }
      }
    }
    ThrowInvalid(field, largest,
                 fmt::format("the automatic frequency grid would need about {:.3g} points (steps "
                             "of pi / (8 tau) = {:.3g} rad/s up to 1e3 rad/s for tau = {:.6g} s, "
                             "at most {}): give omega LO:HI:COUNT",
                             estimate, step, tau, kMaxDelayGridPoints));
  }
  std::vector<double> grid;
  grid.reserve(static_cast<std::size_t>(estimate) + 2);
  double w = lo;
  grid.push_back(w);
  while (true) {
    w = std::min(w * ratio, w + step);
    if (w >= hi * (1.0 - 1e-12)) break;
    grid.push_back(w);
  }
  grid.push_back(hi);
  return grid;
}

std::vector<double> FamilySearchGrid(const FamilyFrequencyOptions& options,
                                     const PlatoonParams& params) {
  std::vector<double> grid = FamilyFrequencyGrid(options, params);
  if (options.points == 0) return grid;
  const double ratio = std::pow(10.0, 1.0 / 250.0);
  const double tau = FamilyDelaySpan(params);
  const auto cut = [&](double step, std::vector<double>& fine) {
    fine.clear();
    for (std::size_t k = 0; k + 1 < grid.size(); ++k) {
      const double end = grid[k + 1] * (1.0 - 1e-12);
      for (double w = grid[k]; w < end; w = std::min(w * ratio, w + step)) {
        fine.push_back(w);
        if (fine.size() > static_cast<std::size_t>(kMaxDelayGridPoints)) return false;
      }
    }
    fine.push_back(grid.back());
    return true;
  };
  std::vector<double> fine;
  if (tau > 0.0 && cut(M_PI / (8.0 * tau), fine)) return fine;
  cut(std::numeric_limits<double>::infinity(), fine);
  return fine;
}

bool IdenticalPredecessorFollowing(const PlatoonParams& params) {
  return params.topology == Topology::kPath && params.identical() && params.rho_x == 0.0 &&
         params.rho_v == 0.0 && params.look_ahead == 1 && params.leader_coupling == 0.0;
}

FamilyFrequency ComputeFamilyFrequency(const PlatoonParams& params,
                                       const FamilyFrequencyOptions& options) {
  options.Validate();
  const FamilyModel check(params);  // validates before the stability decision
  return ComputeFamilyFrequency(params, options, DecideFamilyStability(params));
}

FamilyFrequency ComputeFamilyFrequency(const PlatoonParams& params,
                                       const FamilyFrequencyOptions& options,
                                       const FamilyStability& verdict) {
  FamilyFrequency out;
  const std::vector<double> grid = FamilySearchGrid(options, params);
  const bool automatic = options.points == 0;
  out.omega_min = automatic ? 1e-4 : options.omega_min;
  out.omega_max = automatic ? 1e3 : options.omega_max;
  out.points = static_cast<std::int64_t>(grid.size());
  const FamilyTransfer tf(params);
  out.identical_following = IdenticalPredecessorFollowing(params);
  out.stability = verdict;
  if (out.stability.stable != true) {
    out.reason = out.stability.stable ? "not stable: " + out.stability.reason
                                      : "stability undecided: " + out.stability.reason;
    return out;
  }
  const std::int64_t n = params.n;
  std::vector<Complex> t;
  // |T_N| and every |Gamma_i| at one frequency; -1 where the solve fails (no pole lies on the
  // axis of a stable platoon, so only a value beyond the double range does).
  const auto eval = [&](double w, std::vector<double>& gamma) {
    ++out.evaluations;
    if (!tf.EvaluateAll({0.0, w}, t)) return -1.0;
    gamma.resize(static_cast<std::size_t>(n));
    for (std::int64_t i = 2; i <= n; ++i) {
      gamma[static_cast<std::size_t>(i - 1)] = std::abs(t[i - 1] / t[i - 2]);
    }
    return std::abs(t[n - 1]);
  };
  std::vector<double> gamma;
  double best = -1.0;
  std::size_t best_k = 0;
  if (n >= 2) {
    out.gamma.resize(static_cast<std::size_t>(n - 1));
    for (std::int64_t i = 2; i <= n; ++i) out.gamma[i - 2] = {i, -1.0, 0.0};
  }
  std::vector<std::size_t> gamma_k(out.gamma.size(), 0);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const double mag = eval(grid[k], gamma);
    if (!(mag >= 0) || !std::isfinite(mag)) {
      out.reason = fmt::format(
          "|T_i(j w)| leaves the range of double at w = {:.6g} rad/s (N = {}): no norm", grid[k], n);
      return out;
    }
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
  // w = 0 is a candidate of every sup: the steady state, where T_i(0) = 1 for a platoon that
  // follows its leader, and where a low-frequency peak that the grid's lowest point does not
  // reach is attained.
  std::vector<double> at_zero;
  const double zero = eval(0.0, at_zero);
  if (zero > best) {
    best = zero;
    out.peak_frequency = 0.0;
  }
  out.hinf_norm = best;
  const auto worst_of = [&] {
    std::size_t worst = 0;
    for (std::size_t g = 1; g < out.gamma.size(); ++g) {
      if (out.gamma[g].value > out.gamma[worst].value) worst = g;
    }
    return worst;
  };
  if (!out.gamma.empty()) {
    const std::size_t worst = worst_of();
    GammaPeak& w = out.gamma[worst];
    refine(gamma_k[worst], [&](double x) {
      eval(x, scratch);
      return scratch[worst + 1];
    }, w.value, w.frequency);
    if (zero >= 0) {
      for (std::size_t g = 0; g < out.gamma.size(); ++g) {
        if (at_zero[g + 1] > out.gamma[g].value) out.gamma[g] = {out.gamma[g].vehicle, at_zero[g + 1], 0.0};
      }
    }
    out.worst = out.gamma[worst_of()];
    out.string_stable = out.worst.value <= 1.0 + 1e-9;
  }
  return out;
}

HinfGrowth ComputeFamilyHinfGrowth(const PlatoonParams& params, const std::vector<std::int64_t>& ns,
                                   const FamilyFrequencyOptions& options,
                                   const std::function<bool()>& stop,
                                   const PlatoonOfSize& platoon_of_size) {
  options.Validate();
  return ComputeGrowth(ns, [&](std::int64_t n) -> std::optional<GrowthPoint> {
    PlatoonParams p = platoon_of_size ? platoon_of_size(n) : params;
    p.n = n;
    const FamilyFrequency f = ComputeFamilyFrequency(p, options);
    GrowthPoint point;
    point.n = n;
    if (f.hinf_norm) {
      point.hinf_norm = f.hinf_norm;
      point.log_hinf_norm = std::log(*f.hinf_norm);
      point.peak_frequency = f.peak_frequency;
    } else {
      point.reason = f.reason;
    }
    return point;
  }, stop);
}

}  // namespace platoon
