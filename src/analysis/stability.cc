#include "platoon/analysis/stability.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "line_fit.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/common/validation.h"
#include "platoon/model/scenario.h"
#include "platoon/model/system_matrix.h"
#include "platoon/simulation/simulator.h"

namespace platoon {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRhoXTolerance = 1e-12;

std::string Num(double x) { return fmt::format("{:.4g}", x); }

std::string Join(const std::vector<std::string>& parts, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += sep;
    out += parts[i];
  }
  return out;
}

std::string Verdict(const PlatoonParams& p, const StabilityConditions& c) {
  const double abs_beta_v = std::abs(c.beta_v);
  if (c.stable) {
    return fmt::format(
        "stable: conditions I-III of Theorem stability-3rd-order hold; |1 - 2 rho_v| = {} < "
        "margin {} (slack {}); stable for friction a > {}",
        Num(abs_beta_v), Num(c.margin), Num(c.margin - abs_beta_v), Num(*c.critical_friction));
  }
  std::vector<std::string> failures;
  if (!c.condition_i) {
    std::vector<std::string> parts;
    if (!c.friction_positive) parts.push_back(fmt::format("a = {} <= 0", Num(p.friction)));
    if (!c.gx_positive) parts.push_back(fmt::format("gx = {} <= 0", Num(p.gx)));
    if (!c.gv_positive) parts.push_back(fmt::format("gv = {} <= 0", Num(p.gv)));
    if (c.gv_positive && !c.friction_above_ratio) {
      const double ratio = p.gx / p.gv;
      parts.push_back(fmt::format("a = {} <= gx/gv = {} (short by {})", Num(p.friction), Num(ratio),
                                  Num(ratio - p.friction)));
    }
    failures.push_back("condition I fails: " + Join(parts, ", "));
  }
  if (!c.condition_ii) {
    failures.push_back(fmt::format("condition II fails: rho_x = {} != 1/2 (off by {})",
                                   Num(p.rho_x), Num(std::abs(p.rho_x - 0.5))));
  }
  if (!c.condition_iii) {
    if (std::isnan(c.margin)) {
      failures.push_back("condition III cannot hold: its margin needs gv > 0");
    } else {
      failures.push_back(
          fmt::format("condition III fails: |1 - 2 rho_v| = {} >= margin {} "
                      "(short by {})",
                      Num(abs_beta_v), Num(c.margin), Num(abs_beta_v - c.margin)));
    }
  }
  std::string text = Join(failures, "; ");
  if (!c.condition_ii) {
    text += "; no friction or rho_v makes the circular system stable for all N unless rho_x = 1/2";
  } else if (c.critical_friction) {
    text += fmt::format("; stable for friction a > {}", Num(*c.critical_friction));
  }
  if (!c.condition_iii && c.rho_v_range && c.condition_i && c.condition_ii) {
    text += fmt::format(" or for rho_v in ({}, {})", Num(c.rho_v_range->first),
                        Num(c.rho_v_range->second));
  }
  return text;
}

// Records max_t |z_0(t) - z_N(t)| over the run, at each step's end and, because the extreme
// of an oscillation falls inside a step, at three interior points of the dense output.
class EndGapObserver : public StepObserver {
 public:
  EndGapObserver(const Scenario& scenario, std::int64_t n, const std::function<bool()>& stop)
      : scenario_(scenario), n_(n), stop_(stop) {}
  void OnStart(const std::vector<double>& y0) override {
    Record(0.0, y0[static_cast<std::size_t>(n_)]);
  }
  // Vehicle N alone matters: the window's part of the state (O(window)), or the far field.
  void OnStep(const DenseStep& step) override {
    const std::size_t size = static_cast<std::size_t>(step.blocks() * (n_ + 1));
    if (buffer_.size() != size) buffer_.Reset(size);
    const bool inside = step.window().Contains(n_);
    for (int k = 1; k < kInterior + 1; ++k) {
      const double t = step.t0() + (step.t1() - step.t0()) * k / (kInterior + 1.0);
      if (inside) step.WindowStateAt(t, buffer_.data());
      Record(t, inside ? buffer_[static_cast<std::size_t>(n_)] : step.far_field().z(t));
    }
    Record(step.t1(), inside ? step.window_end_state()[n_] : step.far_field().z(step.t1()));
  }
  bool Done() const override { return stop_ && stop_(); }
  double max_gap() const { return max_gap_; }

 private:
  static constexpr int kInterior = 3;
  void Record(double t, double z_n) {
    const double gap = std::abs(scenario_.Leader(t).z - z_n);
    // A non-finite state counts as unbounded (max would silently drop a NaN).
    max_gap_ =
        std::isfinite(gap) ? std::max(max_gap_, gap) : std::numeric_limits<double>::infinity();
  }
  const Scenario& scenario_;
  std::int64_t n_;
  const std::function<bool()>& stop_;
  double max_gap_ = 0.0;
  ZeroBuffer buffer_;
};

}  // namespace

StabilityConditions CheckStability(const PlatoonParams& p) {
  p.Validate();
  RequireApplies(StabilityTheoremApplies(p), "Theorem stability-3rd-order");
  StabilityConditions c;
  c.friction_positive = p.friction > 0;
  c.gx_positive = p.gx > 0;
  c.gv_positive = p.gv > 0;
  c.friction_above_ratio = c.gv_positive && p.friction > p.gx / p.gv;
  c.condition_i = c.friction_positive && c.gx_positive && c.gv_positive && c.friction_above_ratio;

  c.beta_x = 1.0 - 2.0 * p.rho_x;
  c.condition_ii = std::abs(p.rho_x - 0.5) <= kRhoXTolerance;

  c.beta_v = 1.0 - 2.0 * p.rho_v;
  const double scale = c.gv_positive ? std::sqrt(2.0 * p.gv * p.gv * p.gv) : kNaN;
  c.margin = c.gv_positive ? (p.friction * p.gv - p.gx) / scale : kNaN;
  c.condition_iii = std::abs(c.beta_v) < c.margin;  // false for NaN

  if (c.gx_positive && c.gv_positive && c.condition_ii) {
    c.critical_friction = (p.gx + std::abs(c.beta_v) * scale) / p.gv;
  }
  if (c.margin > 0) {
    c.rho_v_range = std::make_pair(std::max(0.0, 0.5 * (1.0 - c.margin)),
                                   std::min(1.0, 0.5 * (1.0 + c.margin)));
  }
  c.stable = c.condition_i && c.condition_ii && c.condition_iii;
  c.verdict = Verdict(p, c);
  return c;
}

PathSpectrum ComputePathSpectrum(const PlatoonParams& params, std::int64_t size_cap) {
  params.Validate();
  RequireAtLeast("path_cap", size_cap, 1);
  if (params.n > size_cap) {
    ThrowInvalid("n", fmt::format("{}", params.n),
                 fmt::format("must be <= {} for the dense path spectrum (use --path-cap to "
                             "raise it)",
                             size_cap));
  }
  PlatoonParams path = params;
  path.topology = Topology::kPath;
  const Eigen::MatrixXd sys = SystemMatrix(path);
  const Eigen::Index m = path.vehicles();
  std::vector<Eigen::Index> followers;
  followers.reserve(static_cast<std::size_t>(path.order * path.n));
  for (int b = 0; b < path.order; ++b) {
    for (Eigen::Index i = 1; i < m; ++i) followers.push_back(b * m + i);
  }
  const Eigen::MatrixXd block = sys(followers, followers);
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(block, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("path spectrum: the QR iteration did not converge");
  }
  PathSpectrum out;
  out.eigenvalues.assign(solver.eigenvalues().begin(), solver.eigenvalues().end());
  out.max_real = -std::numeric_limits<double>::infinity();
  for (const std::complex<double>& e : out.eigenvalues) {
    out.max_real = std::max(out.max_real, e.real());
  }
  return out;
}

std::vector<std::int64_t> DefaultFlockLadder() { return {25, 50, 100, 200, 400}; }

Applicability FlockProbeApplies(const PlatoonParams& params) {
  if (params.identical()) return Applicability::Yes();
  return Applicability::No("per_vehicle", "(per-vehicle parameters)",
                           "the probe simulates the platoon at several sizes N, and fixed "
                           "per-vehicle values describe one size only (draw them with spread "
                           "and seed for every size instead)");
}

FlockProbe ProbeFlockStability(const PlatoonParams& params, const std::vector<std::int64_t>& ladder,
                               const std::function<bool()>& stop,
                               const PlatoonOfSize& platoon_of_size) {
  params.Validate();
  if (!platoon_of_size) RequireApplies(FlockProbeApplies(params), "the flock probe");
  if (ladder.size() < 2) {
    ThrowInvalid("flock_n", fmt::format("[{}]", fmt::join(ladder, ", ")),
                 "needs at least two platoon sizes");
  }
  for (std::size_t i = 0; i < ladder.size(); ++i) {
    if (ladder[i] < 1 || (i > 0 && ladder[i] <= ladder[i - 1])) {
      ThrowInvalid("flock_n", fmt::format("[{}]", fmt::join(ladder, ", ")),
                   "must be strictly increasing sizes >= 1");
    }
  }
  const auto start = std::chrono::steady_clock::now();
  FlockProbe probe;
  const Scenario scenario;  // leader step with unit velocity, eq. initCond
  SolverOptions options;
  // The maximum gap is needed to a few digits only; the default 1e-8 costs ~2x the steps.
  options.rtol = 1e-7;
  options.atol = 1e-9;
  for (const std::int64_t n : ladder) {
    PlatoonParams p = platoon_of_size ? platoon_of_size(n) : params;
    p.n = n;
    p.topology = Topology::kPath;
    p.Validate();
    // The nominal platoon's wave speeds set the horizon, so that every member of a drawn family
    // is watched equally long.
    PlatoonParams nominal = params;
    nominal.n = n;
    nominal.per_vehicle = {};
    const double size = static_cast<double>(n);
    double horizon = 20.0 * size;
    if (SignalVelocitiesApply(nominal)) {
      const WaveSpeeds w = SignalVelocities(nominal);
      horizon = 8.0 * size * (1.0 / std::abs(w.c_plus) + 1.0 / std::abs(w.c_minus));
    }
    if (stop && stop()) break;
    EndGapObserver observer(scenario, n, stop);
    const SimulationResult result = Simulate(p, scenario, horizon, options, observer);
    const bool diverged =
        result.status == SimulationStatus::kDiverged || !std::isfinite(observer.max_gap());
    probe.n.push_back(n);
    probe.max_error.push_back(observer.max_gap());
    probe.diverged.push_back(diverged);
    probe.horizon.push_back(horizon);
  }
  // A diverged run stopped when some vehicle's error passed the bound, before the wave
  // reached vehicle N at full size: its gap measures nothing, so the fits leave it out.
  std::vector<double> xs, logs, log_y;
  for (std::size_t i = 0; i < probe.n.size(); ++i) {
    if (probe.diverged[i]) continue;
    xs.push_back(static_cast<double>(probe.n[i]));
    logs.push_back(std::log(static_cast<double>(probe.n[i])));
    log_y.push_back(std::log(std::max(probe.max_error[i], std::numeric_limits<double>::min())));
  }
  probe.exponential_rate = probe.power_exponent = kNaN;
  probe.exponential_residual = probe.power_residual = probe.excess_over_quadratic = kNaN;
  if (xs.size() >= 2) {
    std::tie(probe.exponential_rate, probe.exponential_residual) = detail::FitLine(xs, log_y);
    std::tie(probe.power_exponent, probe.power_residual) = detail::FitLine(logs, log_y);
    const double size_ratio = xs.back() / xs.front();
    probe.excess_over_quadratic =
        std::exp(log_y.back() - log_y.front()) / (size_ratio * size_ratio);
  }
  const bool any_diverged =
      std::find(probe.diverged.begin(), probe.diverged.end(), true) != probe.diverged.end();
  // Comparisons with NaN are false: fewer than two finished runs leave only `any_diverged`.
  const bool exponential = any_diverged || (probe.exponential_residual < probe.power_residual &&
                                            probe.excess_over_quadratic > 10.0);
  probe.growth = exponential ? FlockGrowth::kExponential : FlockGrowth::kSubExponential;
  probe.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return probe;
}

std::string_view FlockGrowthName(FlockGrowth growth) {
  switch (growth) {
    case FlockGrowth::kExponential:
      return "exponential";
    case FlockGrowth::kSubExponential:
      return "sub-exponential";
  }
  return "sub-exponential";
}

}  // namespace platoon
