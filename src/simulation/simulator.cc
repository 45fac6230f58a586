#include "platoon/simulation/simulator.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "platoon/common/validation.h"
#include "platoon/simulation/delay_integrator.h"
#include "platoon/simulation/rational_integrator.h"
#include "platoon/simulation/stepper.h"

namespace platoon {
namespace {

// max_i |z_0 - z_i| over the followers at the end of `step`, or +inf when a position is not
// finite: the window's vehicles, and the far field once for all the others. Only positions
// are checked: a non-finite velocity or acceleration reaches them within one step.
double MaxSpacingError(const PlatoonParams& params, const Scenario& scenario,
                       const DenseStep& step) {
  const double t = step.t1();
  const double* y = step.window_end_state();
  const ActiveWindow& window = step.window();
  const bool path = params.topology == Topology::kPath;
  const double z0 = path ? scenario.Leader(t).z : window.Contains(0) ? y[0] : step.far_field().z(t);
  double worst = 0.0;
  bool finite = std::isfinite(z0);
  const auto add = [&](double z) {
    const double d = std::abs(z0 - z);
    worst = d > worst ? d : worst;
    finite &= d <= HUGE_VAL;  // false for NaN
  };
  for (const VehicleRange& r : window.ranges()) {
    for (std::int64_t i = std::max<std::int64_t>(r.first, 1); i <= r.last; ++i) add(y[i]);
  }
  for (const VehicleRange& r : window.outside()) {
    if (r.last >= 1) add(step.far_field().z(t));
  }
  return finite ? worst : HUGE_VAL;
}

bool UseRational(const PlatoonParams& params, const Scenario& scenario,
                 const SolverOptions& options) {
  if (options.integrator == Integrator::kRational) return true;
  // auto avoids the rational method below its round-off floor (rational_integrator.h).
  return options.integrator == Integrator::kAuto && RationalIntegratorApplies(params, scenario) &&
         options.rtol >= kRationalRtolFloor &&
         RationalIntegratorAccurate(params, scenario, options);
}

}  // namespace

std::string_view StatusName(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted:
      return "completed";
    case SimulationStatus::kDiverged:
      return "diverged";
    case SimulationStatus::kStepLimit:
      return "step_limit";
    case SimulationStatus::kStepUnderflow:
      return "step_underflow";
  }
  return "completed";
}

std::string_view StatusMeaning(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted:
      return "";
    case SimulationStatus::kDiverged:
      return "a spacing error passed the divergence bound or the state stopped being finite";
    case SimulationStatus::kStepLimit:
      return "max_steps accepted steps did not reach t_end (raise --max-steps)";
    case SimulationStatus::kStepUnderflow:
      return "the step size fell below the resolution of t: the tolerances cannot be met in "
             "double precision (values or rates beyond its range)";
  }
  return "";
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

Integrator ParseIntegrator(std::string_view field, std::string_view text) {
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

// The one step loop of every integrator.
SimulationResult Simulate(const PlatoonParams& params, const Scenario& scenario, double t_end,
                          const SolverOptions& options, StepObserver& observer) {
  params.Validate();
  scenario.Validate(params);
  options.Validate();
  RequirePositive("t_end", t_end);
  const bool delayed = params.delayed();
  if (delayed && options.integrator == Integrator::kRational) {
    ThrowInvalid("integrator", "\"rational\"",
                 fmt::format("does not take delays ({} = {} s): its steps solve x' = A x at one "
                             "instant, and a delay equation needs the history of the method of "
                             "steps; use \"auto\" or \"dopri5\"",
                             params.first_delay().field, FormatNumber(params.first_delay().value)));
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const std::unique_ptr<Stepper> stepper =
      delayed ? MakeDelayStepper(params, scenario, options)
      : UseRational(params, scenario, options) ? MakeRationalStepper(params, scenario, options)
                                               : MakeDopri5Stepper(params, scenario, options);
  SimulationResult result;
  const double bound = options.EffectiveBound(params);
  observer.OnStart(stepper->state());

  std::vector<double> stops =
      delayed ? DelayBreakpoints(params, scenario, t_end) : scenario.Breakpoints(t_end);
  stops.push_back(t_end);
  double t = 0.0;
  double h = std::min(1e-3, t_end);
  // HUGE_VAL without delays, so that min() leaves h as it is.
  const double h_cap = stepper->max_step();
  bool stopped = false;
  for (std::size_t segment = 0; segment < stops.size() && !stopped; ++segment) {
    const double t_stop = stops[segment];
    // The jumps at t = 0 are in the initial state.
    if (segment > 0) {
      const std::vector<StateJump> jumps = scenario.Jumps(params, t);
      if (!jumps.empty()) stepper->Jump(jumps);
    }
    stepper->BeginSegment(t);
    while (t < t_stop) {
      if (result.stats.steps >= options.max_steps) {
        result.status = SimulationStatus::kStepLimit;
        stopped = true;
        break;
      }
      h = std::min(h, h_cap);
      const bool clamped = h >= t_stop - t;
      const double h_try = clamped ? t_stop - t : h;
      const double t_new = clamped ? t_stop : t + h_try;
      const Stepper::Trial trial = stepper->TryStep(t, h_try, t_new);
      if (!trial.accepted) {
        ++result.stats.rejected_steps;
        h = trial.h_next;
        if (observer.Done()) {  // an interruption acts between attempts too
          stopped = true;
          break;
        }
        // A step size that no longer moves t (or is not a number) cannot recover: the error
        // control has failed on this problem.
        if (!(h > 0) || t + h == t) {
          result.status = SimulationStatus::kStepUnderflow;
          stopped = true;
          break;
        }
        continue;
      }
      ++result.stats.steps;
      result.stats.window_rows += stepper->step().window().size();
      result.stats.window_vehicles = stepper->step().window().size();
      observer.OnStep(stepper->step());
      const double worst = MaxSpacingError(params, scenario, stepper->step());
      stepper->Advance();
      t = t_new;
      h = clamped ? std::max(h, trial.h_next) : trial.h_next;
      result.max_abs_spacing_error = std::max(result.max_abs_spacing_error, worst);
      if (!(worst <= bound)) {
        result.status = SimulationStatus::kDiverged;
        stopped = true;
        break;
      }
      if (observer.Done()) {
        stopped = true;
        break;
      }
    }
  }
  result.t_final = t;
  stepper->Report(result.stats);
  result.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

StateView::StateView(const PlatoonParams& params, const Scenario& scenario, double t,
                     const double* y)
    : t_(t), y_(y), m_(params.vehicles()), spacing_(scenario.spacing), headway_(params.headway) {
  if (params.topology == Topology::kPath) {
    const LeaderState leader = scenario.Leader(t);
    z0_ = leader.z;
    v0_ = leader.v;
    a0_ = leader.a;
  } else {
    z0_ = y[0];
    v0_ = y[m_];
    if (params.order == 3) a0_ = y[2 * m_];
  }
}

StateView::StateView(const PlatoonParams& params, const Scenario& scenario, double t,
                     const double* y, const ActiveWindow& window, FarField far)
    : StateView(params, scenario, t, y) {
  if (window.full()) return;
  window_ = &window;
  far_z_ = far.z(t);
  far_v_ = far.velocity;
  if (params.topology == Topology::kCircular && !window.Contains(0)) {
    z0_ = far_z_;
    v0_ = far_v_;
    a0_ = 0.0;
  }
}

void DenseStep::StateAt(double t, std::vector<double>& y) const {
  const ActiveWindow& w = window();
  const std::int64_t m = w.vehicles();
  const int blocks = this->blocks();
  y.resize(static_cast<std::size_t>(blocks * m));
  WindowStateAt(t, y.data());
  FillFarField(w, far_field(), t, blocks, y.data());
}

void DenseStep::PositionsAt(double t, double* z) const {
  WindowPositionsAt(t, z);
  FillFarField(window(), far_field(), t, 1, z);
}

SampleGrid SampleGrid::Regular(double t_end, double dt) {
  RequirePositive("t_end", t_end);
  RequirePositive("dt", dt);
  // The 1e-12 keeps a t_end that is a multiple of dt up to rounding on the grid.
  const double count = std::floor(t_end / dt * (1.0 + 1e-12));
  if (!(count < 0x1p53)) {
    ThrowInvalid("dt", dt,
                 fmt::format("gives more than 2^53 samples for t_end = {}", FormatNumber(t_end)));
  }
  SampleGrid grid;
  grid.t_end_ = t_end;
  grid.dt_ = dt;
  grid.size_ = static_cast<std::int64_t>(count) + 1;
  grid.tail_ = std::min(count * dt, t_end) < t_end;
  if (grid.tail_) ++grid.size_;
  return grid;
}

SampleGrid::SampleGrid(std::vector<double> times) : list_(std::move(times)) {
  if (list_.empty()) ThrowInvalid("times", "[]", "must list at least one sample time");
  for (std::size_t k = 0; k < list_.size(); ++k) {
    if (!(list_[k] >= 0.0) || !std::isfinite(list_[k]) || (k > 0 && !(list_[k] > list_[k - 1]))) {
      ThrowInvalid("times", list_[k], "must be finite, >= 0 and increasing");
    }
  }
}

Sampler::Sampler(const PlatoonParams& params, const Scenario& scenario, SampleGrid times, Sink sink)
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
      sink_(StateView(params_, scenario_, t, step.window_end_state(), step.window(),
                      step.far_field()));
    } else {
      if (buffer_.size() == 0) buffer_.Reset(static_cast<std::size_t>(params_.state_size()));
      step.WindowStateAt(t, buffer_.data());
      sink_(StateView(params_, scenario_, t, buffer_.data(), step.window(), step.far_field()));
    }
    ++next_;
  }
}

}  // namespace platoon
