#include "platoon/analysis/family_frequency.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "platoon/common/validation.h"
#include "platoon/linalg/banded_lu.h"
#include "platoon/model/system_matrix.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

// Roots of c[0] + c[1] s + ... + c[d] s^d (c[d] != 0) as the companion matrix's eigenvalues.
std::vector<Complex> PolynomialRoots(const std::vector<double>& c) {
  std::size_t d = c.size() - 1;
  while (d > 0 && c[d] == 0.0) --d;
  if (d == 0) return {};
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
  for (std::size_t k = 1; k < d; ++k) m(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k - 1)) = 1.0;
  for (std::size_t k = 0; k < d; ++k) {
    m(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d - 1)) = -c[k] / c[d];
  }
  const Eigen::VectorXcd ev = m.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

FamilyStability FromPoles(const std::vector<Complex>& poles, FamilyStabilityMethod method) {
  FamilyStability out;
  out.method = method;
  double worst = -HUGE_VAL;
  std::int64_t unstable = 0;
  for (const Complex& p : poles) {
    worst = std::max(worst, p.real());
    if (p.real() >= 0) ++unstable;
  }
  out.max_real = worst;
  out.unstable_poles = unstable;
  out.stable = unstable == 0;
  if (unstable > 0) {
    out.reason = fmt::format("{} poles in the closed right half plane (max Re = {:.6g})", unstable,
                             worst);
  }
  return out;
}

constexpr std::int64_t kDenseCap = 1200;  // blocks * N

}  // namespace

std::string_view FamilyStabilityMethodName(FamilyStabilityMethod method) {
  switch (method) {
    case FamilyStabilityMethod::kVehicleBlocks:
      return "vehicle blocks";
    case FamilyStabilityMethod::kDense:
      return "dense spectrum";
    case FamilyStabilityMethod::kUndecided:
      return "undecided";
  }
  return "undecided";
}

FamilyTransfer::FamilyTransfer(const PlatoonParams& params) : model_(params) {
  rows_.reserve(static_cast<std::size_t>(params.n));
  for (std::int64_t i = 1; i <= params.n; ++i) rows_.push_back(model_.Row(i));
}

bool FamilyTransfer::EvaluateAll(Complex s, std::vector<Complex>& out) const {
  const std::int64_t n = model_.n();
  const int kl = model_.params().look_ahead;
  BandedSystem<Complex> a(n, kl, 1);
  for (std::int64_t i = 1; i <= n; ++i) {
    const FamilyRow& r = rows_[static_cast<std::size_t>(i - 1)];
    const std::int64_t row = i - 1;
    a.at(row, row) += model_.Own(s, i);
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& k = r.terms[static_cast<std::size_t>(t)];
      const Complex c = k.z + s * (k.v + s * k.a);
      if (k.j == 0) {
        a.rhs(row) += c;  // Z_0 = 1
      } else {
        a.at(row, k.j - 1) -= c;
      }
    }
    if (model_.feedforward()) {
      if (i == 1) {
        a.rhs(row) += model_.Feed(s, 0);
      } else {
        a.at(row, row - 1) -= model_.Feed(s, i - 1);
      }
    }
  }
  if (!a.Solve()) return false;
  out.resize(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = a.rhs(i);
  return true;
}

FamilyStability DecideFamilyStability(const PlatoonParams& params) {
  const FamilyModel model(params);
  const std::int64_t n = params.n;
  bool following = true;
  for (std::int64_t i = 1; i <= n && following; ++i) {
    const VehicleParams v = params.Vehicle(i);
    following = v.rho_x == 0.0 && v.rho_v == 0.0;
  }
  if (following) {
    // Row i's own polynomial: D_i(s) - (z + s v + s^2 a) of its own term, times q_i.
    std::vector<Complex> poles;
    for (std::int64_t i = 1; i <= n; ++i) {
      const FamilyRow r = model.Row(i);
      StencilTerm own;
      for (int t = 0; t < r.count; ++t) {
        if (r.terms[static_cast<std::size_t>(t)].j == i) own = r.terms[static_cast<std::size_t>(t)];
      }
      std::vector<double> c;
      if (params.order == 2) {
        c = {-own.z, -own.v, 1.0};
      } else {
        // s^2 (s + p) (1 + h s [ff]) - q (z + s v + s^2 a)
        const double h = params.feedforward ? params.headway : 0.0;
        c = {-r.q * own.z, -r.q * own.v, r.p - r.q * own.a, 1.0 + h * r.p, h};
      }
      for (const Complex& p : PolynomialRoots(c)) poles.push_back(p);
    }
    return FromPoles(poles, FamilyStabilityMethod::kVehicleBlocks);
  }
  if (params.blocks() * n > kDenseCap) {
    FamilyStability out;
    out.reason = fmt::format(
        "a bidirectional member of the family (rho_x or rho_v > 0) is decided by its dense "
        "spectrum up to blocks x N = {}; here {} x {} = {}",
        kDenseCap, params.blocks(), n, params.blocks() * n);
    return out;
  }
  const Eigen::MatrixXd sys = SystemMatrix(params);
  const std::int64_t m = n + 1;
  std::vector<Eigen::Index> keep;
  for (int b = 0; b < params.blocks(); ++b) {
    for (std::int64_t i = 1; i <= n; ++i) keep.push_back(static_cast<Eigen::Index>(b * m + i));
  }
  Eigen::MatrixXd f(keep.size(), keep.size());
  for (std::size_t r = 0; r < keep.size(); ++r) {
    for (std::size_t c = 0; c < keep.size(); ++c) f(r, c) = sys(keep[r], keep[c]);
  }
  const Eigen::VectorXcd ev = f.eigenvalues();
  return FromPoles({ev.data(), ev.data() + ev.size()}, FamilyStabilityMethod::kDense);
}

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
