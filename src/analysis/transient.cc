#include "platoon/analysis/transient.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "platoon/analysis/applicability.h"
#include "platoon/analysis/family_stability.h"
#include "platoon/analysis/frequency.h"
#include "platoon/common/validation.h"
#include "step_polynomial.h"

namespace platoon {
namespace {

using detail::StepPolynomial;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Neumaier's compensated sum: the total of ~1e8 positive terms stays exact to ~1e-16.
struct CompensatedSum {
  double sum = 0.0;
  double comp = 0.0;
  void Add(double x) {
    const double t = sum + x;
    comp += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value() const { return sum + comp; }
};

class TransientObserver : public StepObserver {
 public:
  TransientObserver(const PlatoonParams& params, const Scenario& scenario,
                    const TransientOptions& options, double fallback_window,
                    const std::function<bool()>& stop)
      : params_(params),
        scenario_(scenario),
        options_(options),
        stop_(stop),
        n_(params.n),
        fallback_window_(fallback_window) {
    for (auto& z : nodes_) z.resize(static_cast<std::size_t>(n_ + 1));
    integrals_.resize(static_cast<std::size_t>(n_ + 1));
  }

  void OnStart(const std::vector<double>& y0) override {
    std::copy(y0.begin(), y0.begin() + n_ + 1, nodes_[0].begin());
    cumulative_.push_back({0.0, 0.0});
  }

  // With an active window whose far field is at rest, only the window's vehicles are
  // interpolated: every buffer is written on windows alone, which only grow, so the others
  // hold the far field's z = 0, and the far vehicles' share of E is one integral of |z_0|
  // times their number. A moving far field takes the full state.
  void OnStep(const DenseStep& step) override {
    const double t0 = step.t0(), t1 = step.t1(), h = t1 - t0;
    const ActiveWindow& window = step.window();
    const bool windowed = !window.full() && step.far_field().velocity == 0.0;
    // nodes_[0] holds z at t0 (the previous step's end).
    for (int k = 1; k < StepPolynomial::kDegree; ++k) {
      const double t = t0 + h * k / StepPolynomial::kDegree;
      if (windowed) {
        step.WindowPositionsAt(t, nodes_[k].data());
      } else {
        step.PositionsAt(t, nodes_[k].data());
      }
    }
    if (windowed) {
      const double* end = step.window_end_state();
      nodes_[5][0] = end[0];
      for (const VehicleRange& r : window.ranges()) {
        std::copy(end + r.first, end + r.last + 1, nodes_[5].begin() + r.first);
      }
    } else {
      const auto& end = step.end_state();
      std::copy(end.begin(), end.begin() + n_ + 1, nodes_[5].begin());
    }
    std::array<double, 6> z0;
    for (int k = 0; k < 6; ++k) z0[k] = scenario_.Leader(t0 + h * k / 5.0).z;

    std::array<const double*, 6> nodes;
    for (int k = 0; k < 6; ++k) nodes[k] = nodes_[k].data();
    CompensatedSum step_total;
    if (windowed) {
      std::int64_t far = n_;
      for (const VehicleRange& r : window.ranges()) {
        const std::int64_t first = std::max<std::int64_t>(r.first, 1);
        if (first > r.last) continue;
        StepPolynomial::AbsIntegralBatch(z0, nodes, first, r.last + 1, integrals_.data());
        for (std::int64_t i = first; i <= r.last; ++i) step_total.Add(h * integrals_[i]);
        far -= r.last - first + 1;
      }
      if (far > 0) {
        static const std::array<double, 1> kRest{0.0};
        std::array<const double*, 6> rest;
        rest.fill(kRest.data());
        double one = 0.0;
        StepPolynomial::AbsIntegralBatch(z0, rest, 0, 1, &one);
        step_total.Add(static_cast<double>(far) * h * one);
      }
    } else {
      StepPolynomial::AbsIntegralBatch(z0, nodes, 1, n_ + 1, integrals_.data());
      for (std::int64_t i = 1; i <= n_; ++i) {
        step_total.Add(h * integrals_[i]);
      }
    }
    std::array<double, 6> e;
    for (int k = 0; k < 6; ++k) e[k] = z0[k] - nodes_[k][n_];
    TrackLastVehicle(StepPolynomial::FromNodeValues(e), t0, h);
    total_.Add(step_total.value());
    cumulative_.push_back({t1, total_.value()});
    std::swap(nodes_[0], nodes_[5]);
    CheckTail(t1);
  }

  bool Done() const override { return done_ || (stop_ && stop_()); }

  void Fill(TransientMeasurement& m) const {
    m.half_period_found = half_period_found_;
    m.half_period = half_period_found_ ? half_period_ : kNaN;
    m.amplitudes = complete_amplitudes_;
    m.amplitude_ratios.clear();
    for (std::size_t k = 1; k < m.amplitudes.size(); ++k) {
      m.amplitude_ratios.push_back(m.amplitudes[k] / m.amplitudes[k - 1]);
    }
    m.total_abs_error = total_.value();
    m.tail_estimate = tail_estimate_;
    m.converged = done_;
  }

 private:
  // Half period and amplitudes of e_N = z_0 - z_N on this step.
  void TrackLastVehicle(const StepPolynomial& p, double t0, double h) {
    double a = 0.0;  // theta where the current piece starts
    while (a < 1.0) {
      double b = 1.0;
      if (!half_period_found_) {
        // e_N > 0 from t = 0+ (the leader moves first); T is its first root.
        std::vector<double> roots = p.RootsIn(a, 1.0);
        if (p(1.0) == 0.0 && t0 + h > 0) roots.push_back(1.0);
        if (!roots.empty()) b = roots.front();
        running_max_ = std::max(running_max_, p.MaxAbs(a, b));
        if (!roots.empty()) {
          half_period_found_ = true;
          half_period_ = t0 + h * b;
          complete_amplitudes_.push_back(running_max_);
          running_max_ = 0.0;
        }
      } else {
        const double t_a = t0 + h * a;
        const double window_end = half_period_ * (std::floor(t_a / half_period_ + 1e-12) + 1.0);
        b = std::min(1.0, (window_end - t0) / h);
        if (b <= a) b = std::min(1.0, a + 1e-12);
        running_max_ = std::max(running_max_, p.MaxAbs(a, b));
        if (b < 1.0 || window_end <= t0 + h) {
          if (static_cast<int>(complete_amplitudes_.size()) < options_.amplitudes) {
            complete_amplitudes_.push_back(running_max_);
          }
          running_max_ = 0.0;
        }
      }
      a = b;
    }
  }

  double CumulativeAt(double t) const {
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), t,
                                     [](double x, const auto& c) { return x < c.first; });
    return it == cumulative_.begin() ? 0.0 : std::prev(it)->second;
  }

  void CheckTail(double t) {
    const double w = half_period_found_ ? half_period_ : fallback_window_;
    if (!(w > 0)) return;
    const auto windows = static_cast<std::int64_t>(std::floor(t / w));
    if (windows == checked_windows_) return;
    checked_windows_ = windows;
    if (half_period_found_ && static_cast<int>(complete_amplitudes_.size()) < options_.amplitudes) {
      return;
    }
    if (windows < 4) return;
    const auto window = [&](std::int64_t j) {  // integral over [(j-1) w, j w]
      return CumulativeAt(static_cast<double>(j) * w) -
             CumulativeAt(static_cast<double>(j - 1) * w);
    };
    const double w3 = window(windows), w2 = window(windows - 1), w1 = window(windows - 2);
    if (!(w2 > 0) || !(w1 > 0)) return;
    const double r = std::max(w3 / w2, w2 / w1);
    if (!(r < 1.0)) return;
    // Covers everything after windows * w, so also the part already integrated.
    const double tail = w3 * r / (1.0 - r);
    tail_estimate_ = tail;
    if (tail <= options_.error_rtol * total_.value()) done_ = true;
  }

  const PlatoonParams& params_;
  const Scenario& scenario_;
  const TransientOptions& options_;
  const std::function<bool()>& stop_;
  std::int64_t n_;
  double fallback_window_;
  std::array<std::vector<double>, 6> nodes_;
  std::vector<double> integrals_;
  CompensatedSum total_;
  std::vector<std::pair<double, double>> cumulative_;  // (t, E up to t)
  bool half_period_found_ = false;
  double half_period_ = 0.0;
  double running_max_ = 0.0;
  std::vector<double> complete_amplitudes_;
  std::int64_t checked_windows_ = 0;
  double tail_estimate_ = kNaN;
  bool done_ = false;
};

// Whether every pole of the path platoon's followers is in the open left half plane (false
// when undecided): the paper's member by the argument principle of DecideFrequencyStability
// (O(1) per frequency for identical vehicles: milliseconds at N = 1200), any other member of
// the family by DecideFamilyStability.
bool StableForThisN(const PlatoonParams& params) {
  if (params.paper_member()) {
    return DecideFrequencyStability(params, FrequencyInput{}, FrequencyOutput::kError)
        .stable.value_or(false);
  }
  return DecideFamilyStability(params).stable.value_or(false);
}

double RelativeError(double predicted, double measured) {
  if (!std::isfinite(measured) || measured == 0.0) return kNaN;
  return std::log(std::abs(predicted / measured - 1.0));
}

}  // namespace

void TransientOptions::Validate() const {
  if (amplitudes < 1) ThrowInvalid("amplitudes", static_cast<double>(amplitudes), "must be >= 1");
  RequirePositive("error_rtol", error_rtol);
  RequireFinite("horizon", horizon);
  if (horizon < 0) ThrowInvalid("horizon", horizon, "must be >= 0 (0: automatic)");
  solver.Validate();
}

TransientReport AnalyzeTransient(const PlatoonParams& params, const TransientOptions& options,
                                 const std::function<bool()>& stop) {
  params.Validate();
  options.Validate();
  RequireApplies(TransientApplies(params), "the leader-step transient");
  Scenario scenario;  // leader step with unit velocity (eq. initCond)
  scenario.disturbances = options.disturbances;
  scenario.Validate(params);
  TransientReport report;
  const Applicability predictable = SignalVelocitiesApply(params);
  // The undisturbed half period still sizes the windows and the horizon.
  std::optional<TransientPrediction> undisturbed;
  if (predictable) undisturbed = PredictTransient(params);
  if (!predictable) {
    report.prediction_reason = predictable.reason();
  } else if (!options.disturbances.empty()) {
    report.prediction_reason =
        "the predictions are for the undisturbed leader step, and disturbances are given";
  } else {
    report.predicted = undisturbed;
  }
  const double predicted_t = undisturbed ? undisturbed->half_period : 0.0;
  const double fallback_window = std::isfinite(predicted_t) && predicted_t > 0
                                     ? predicted_t
                                     : 10.0 * static_cast<double>(params.n);
  const double horizon = options.horizon > 0 ? options.horizon : 400.0 * fallback_window;

  TransientMeasurement& m = report.measured;
  SimulationResult sim;
  {
    TransientObserver observer(params, scenario, options, fallback_window, stop);
    sim = Simulate(params, scenario, horizon, options.solver, observer);
    observer.Fill(m);
  }
  if (sim.status == SimulationStatus::kDiverged && options.solver.divergence_bound == 0 &&
      std::isfinite(sim.max_abs_spacing_error) && !(stop && stop()) &&
      StableForThisN(params)) {
    SolverOptions solver = options.solver;
    solver.divergence_bound = kStableDivergenceBound;
    TransientObserver observer(params, scenario, options, fallback_window, stop);
    sim = Simulate(params, scenario, horizon, solver, observer);
    observer.Fill(m);
  }
  m.status = sim.status;
  m.t_final = sim.t_final;
  m.stats = sim.stats;
  if (m.status != SimulationStatus::kCompleted) {
    // A run that diverged or ended early measured nothing of the leader step's transient: what
    // it saw before the stop is not T, A_k or E (every output then shows them as absent).
    m.half_period_found = false;
    m.half_period = kNaN;
    m.amplitudes.clear();
    m.amplitude_ratios.clear();
    m.total_abs_error = kNaN;
    m.tail_estimate = kNaN;
    m.converged = false;
  }

  if (!report.predicted) return report;
  TransientRelativeErrors& r = report.relative_errors.emplace();
  const TransientPrediction& p = *report.predicted;
  r.first_amplitude =
      m.amplitudes.empty() ? kNaN : RelativeError(p.first_amplitude, m.amplitudes[0]);
  for (double ratio : m.amplitude_ratios)
    r.amplitude_ratios.push_back(RelativeError(p.amplitude_ratio, ratio));
  r.half_period = m.half_period_found ? RelativeError(p.half_period, m.half_period) : kNaN;
  return report;
}

}  // namespace platoon
