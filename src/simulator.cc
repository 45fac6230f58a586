#include "platoon/simulator.h"

#include <fmt/format.h>

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <boost/range/iterator_range.hpp>
#include <cmath>

#include "platoon/platoon_rhs.h"
#include "platoon/rational_integrator.h"
#include "platoon/validation.h"
#include "step_loop.h"

namespace platoon {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;
using Dopri5 = odeint::runge_kutta_dopri5<State>;
using ErrorChecker =
    odeint::default_error_checker<double, odeint::range_algebra, odeint::default_operations>;
using Controlled = odeint::controlled_runge_kutta<Dopri5, ErrorChecker>;

class Dopri5DenseStep final : public DenseStep {
 public:
  Dopri5DenseStep(const Dopri5& stepper, const State& y0, const State& f0, double t0,
                  const State& y1, const State& f1, double t1, int blocks)
      : stepper_(stepper), y0_(y0), f0_(f0), y1_(y1), f1_(f1), t0_(t0), t1_(t1), blocks_(blocks) {}
  double t0() const override { return t0_; }
  double t1() const override { return t1_; }
  const std::vector<double>& end_state() const override { return y1_; }
  void StateAt(double t, std::vector<double>& y) const override {
    y.resize(y1_.size());
    if (t >= t1_) {
      std::copy(y1_.begin(), y1_.end(), y.begin());
    } else if (t <= t0_) {
      std::copy(y0_.begin(), y0_.end(), y.begin());
    } else {
      stepper_.calc_state(t, y, y0_, f0_, t0_, y1_, f1_, t1_);
    }
  }
  void PositionsAt(double t, double* z) const override {
    // range_algebra iterates over the output range's length, so a range over the first
    // block evaluates the continuous extension for the positions alone.
    const std::size_t m = y1_.size() / blocks_;
    boost::iterator_range<double*> out(z, z + m);
    stepper_.calc_state(t, out, y0_, f0_, t0_, y1_, f1_, t1_);
  }

 private:
  const Dopri5& stepper_;
  const State& y0_;
  const State& f0_;
  const State& y1_;
  const State& f1_;
  double t0_, t1_;
  int blocks_;
};

}  // namespace

std::string_view StatusName(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted:
      return "completed";
    case SimulationStatus::kDiverged:
      return "diverged";
    case SimulationStatus::kStepLimit:
      return "step_limit";
  }
  return "completed";
}

std::string_view IntegratorName(Integrator integrator) {
  switch (integrator) {
    case Integrator::kAuto:
      return "auto";
    case Integrator::kDopri5:
      return "dopri5";
    case Integrator::kRational:
      return "rational";
  }
  return "auto";
}

Integrator ParseIntegrator(std::string_view text, std::string_view field) {
  if (text == "auto") return Integrator::kAuto;
  if (text == "dopri5") return Integrator::kDopri5;
  if (text == "rational") return Integrator::kRational;
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be \"auto\", \"dopri5\" or \"rational\"");
}

void SolverOptions::Validate() const {
  RequirePositive("rtol", rtol);
  RequirePositive("atol", atol);
  RequireFinite("divergence_bound", divergence_bound);
  if (divergence_bound < 0) ThrowInvalid("divergence_bound", divergence_bound, "must be >= 0");
  RequireAtLeast("max_steps", max_steps, 1);
}

double SolverOptions::EffectiveBound(const PlatoonParams& params) const {
  return divergence_bound > 0 ? divergence_bound : 1e6 * static_cast<double>(params.n);
}

StateView::StateView(const PlatoonParams& params, const Scenario& scenario, double t,
                     const double* y)
    : t_(t), y_(y), m_(params.vehicles()), spacing_(scenario.spacing) {
  if (params.topology == Topology::kPath) {
    const LeaderState leader = scenario.Leader(t);
    z0_ = leader.z;
    v0_ = leader.v;
  } else {
    z0_ = y[0];
    v0_ = y[m_];
  }
}

SimulationResult Simulate(const PlatoonParams& params, const Scenario& scenario, double t_end,
                          const SolverOptions& options, StepObserver& observer) {
  params.Validate();
  scenario.Validate(params);
  options.Validate();
  RequirePositive("t_end", t_end);
  // auto avoids the rational method below its round-off floor (rational_integrator.h).
  const bool auto_rational = options.integrator == Integrator::kAuto &&
                             RationalIntegratorApplies(params, scenario) &&
                             options.rtol >= kRationalRtolFloor;
  if (options.integrator == Integrator::kRational || auto_rational) {
    return SimulateRational(params, scenario, t_end, options, observer);
  }

  const auto wall_start = std::chrono::steady_clock::now();
  SimulationResult result;
  const PlatoonRhs rhs(params, scenario);
  std::int64_t evaluations = 0;
  const auto system = [&rhs, &evaluations](const State& y, State& dydt, double t) {
    ++evaluations;
    rhs.Evaluate(y.data(), dydt.data(), t);
  };
  // a_dxdt = 0: the usual scale atol + rtol |y_i| (as in Hairer's codes and scipy).
  Controlled controlled(ErrorChecker(options.atol, options.rtol, 1.0, 0.0));
  const double bound = options.EffectiveBound(params);

  State y = scenario.InitialState(params);
  State f(y.size()), y_new(y.size()), f_new(y.size());
  double t = 0.0;
  system(y, f, t);
  observer.OnStart(y);

  std::vector<double> stops = scenario.Breakpoints(t_end);
  stops.push_back(t_end);
  double h = std::min(1e-3, t_end);
  bool stopped = false;
  for (std::size_t segment = 0; segment < stops.size() && !stopped; ++segment) {
    const double t_stop = stops[segment];
    if (segment > 0) system(y, f, t);  // the leader's acceleration jumped: restart FSAL
    while (t < t_stop) {
      if (result.stats.steps >= options.max_steps) {
        result.status = SimulationStatus::kStepLimit;
        stopped = true;
        break;
      }
      const bool clamped = h >= t_stop - t;
      double h_try = clamped ? t_stop - t : h;
      double t_try = t;
      if (controlled.try_step(system, y, f, t_try, y_new, f_new, h_try) == odeint::fail) {
        ++result.stats.rejected_steps;
        h = h_try;
        continue;
      }
      if (clamped) t_try = t_stop;
      ++result.stats.steps;
      const Dopri5DenseStep step(controlled.stepper(), y, f, t, y_new, f_new, t_try, params.order);
      observer.OnStep(step);
      const double worst = detail::MaxSpacingError(params, scenario, t_try, y_new);
      std::swap(y, y_new);
      std::swap(f, f_new);
      t = t_try;
      h = clamped ? std::max(h, h_try) : h_try;
      if (detail::StopAfterStep(result, worst, bound, observer)) {
        stopped = true;
        break;
      }
    }
  }
  detail::FinishRun(result, t, evaluations, wall_start);
  return result;
}

std::vector<double> SampleTimes(double t_end, double dt) {
  RequirePositive("t_end", t_end);
  RequirePositive("dt", dt);
  const double count = std::floor(t_end / dt * (1.0 + 1e-12));
  if (count > 1e9) {
    ThrowInvalid("dt", dt,
                 fmt::format("gives more than 1e9 samples for t_end = {}", FormatNumber(t_end)));
  }
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(count) + 2);
  for (std::int64_t k = 0; k <= static_cast<std::int64_t>(count); ++k) {
    times.push_back(std::min(static_cast<double>(k) * dt, t_end));
  }
  if (times.back() < t_end) times.push_back(t_end);
  return times;
}

Sampler::Sampler(const PlatoonParams& params, const Scenario& scenario, std::vector<double> times,
                 Sink sink)
    : params_(params), scenario_(scenario), times_(std::move(times)), sink_(std::move(sink)) {}

void Sampler::OnStart(const std::vector<double>& y0) {
  while (next_ < times_.size() && times_[next_] <= 0.0) {
    sink_(StateView(params_, scenario_, times_[next_], y0.data()));
    ++next_;
  }
}

void Sampler::OnStep(const DenseStep& step) {
  while (next_ < times_.size() && times_[next_] <= step.t1()) {
    const double t = times_[next_];
    if (t >= step.t1()) {
      sink_(StateView(params_, scenario_, t, step.end_state().data()));
    } else {
      step.StateAt(t, buffer_);
      sink_(StateView(params_, scenario_, t, buffer_.data()));
    }
    ++next_;
  }
}

}  // namespace platoon
