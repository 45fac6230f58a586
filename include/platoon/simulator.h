#pragma once
// Adaptive, error-controlled integration of a platoon scenario with dense output.
//
// Two integrators, both with step-size control on |err_i| <= atol + rtol |y_i| (max norm):
// - dopri5 (the reference, any case): Boost.Odeint's Dormand-Prince 5(4) pair
//   (runge_kutta_dopri5) inside odeint's controlled stepper, with the pair's continuous
//   extension as dense output; the right-hand side is PlatoonRhs.
// - rational (path platoon, leader without acceleration): an L-stable order-6 method on the
//   linear error dynamics, with quintic Hermite dense output; see rational_integrator.h.
//   Its tolerances apply to the spacing errors e_i and their derivatives.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "platoon/platoon_params.h"
#include "platoon/scenario.h"

namespace platoon {

enum class SimulationStatus {
  kCompleted,  // reached t_end
  kDiverged,   // max_i |e_i| exceeded the divergence bound, or the state became non-finite
  kStepLimit,  // max_steps accepted steps were not enough to reach t_end
};

std::string_view StatusName(SimulationStatus status);

enum class Integrator {
  kAuto,      // rational where it applies (RationalIntegratorApplies) and rtol >= 1e-11,
              // else dopri5
  kDopri5,    // Boost.Odeint Dormand-Prince 5(4): any topology and scenario; the reference
  kRational,  // L-stable order-6 rational method of rational_integrator.h: linear cases only
};

std::string_view IntegratorName(Integrator integrator);  // "auto", "dopri5", "rational"
Integrator ParseIntegrator(std::string_view text, std::string_view field = "integrator");

struct SolverOptions {
  double rtol = 1e-8;
  double atol = 1e-8;
  // Stop as diverged once max_i |z_0 - z_i| exceeds this bound [m]; 0 means 1e6 N.
  double divergence_bound = 0.0;
  std::int64_t max_steps = 100'000'000;
  Integrator integrator = Integrator::kAuto;

  void Validate() const;
  double EffectiveBound(const PlatoonParams& params) const;
};

struct SolverStats {
  Integrator integrator = Integrator::kDopri5;  // the one that ran (never kAuto)
  std::int64_t steps = 0;                       // accepted steps
  std::int64_t rejected_steps = 0;              // steps rejected by the error control
  std::int64_t rhs_evaluations = 0;             // applications of the right-hand side (or of M)
  std::int64_t linear_solves = 0;               // tridiagonal solves (rational integrator only)
  double wall_seconds = 0.0;
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kCompleted;
  double t_final = 0.0;                // t_end, or the time at which the run stopped
  double max_abs_spacing_error = 0.0;  // max over accepted steps and vehicles of |e_i|
  SolverStats stats;
};

// Read access to the state of all vehicles at one time, in the user's quantities.
class StateView {
 public:
  StateView(const PlatoonParams& params, const Scenario& scenario, double t, const double* y);
  double t() const { return t_; }
  double z(std::int64_t i) const { return i == 0 ? z0_ : y_[i]; }
  double e(std::int64_t i) const { return z0_ - z(i); }  // spacing error z_0 - z_i
  double x(std::int64_t i) const { return z(i) - static_cast<double>(i) * spacing_; }
  double v(std::int64_t i) const { return i == 0 ? v0_ : y_[m_ + i]; }

 private:
  double t_;
  const double* y_;
  std::int64_t m_;
  double z0_, v0_;
  double spacing_;
};

// The continuous extension of one accepted step [t0, t1].
class DenseStep {
 public:
  virtual ~DenseStep() = default;
  virtual double t0() const = 0;
  virtual double t1() const = 0;
  // Full state (blocks of N+1 as in SystemMatrix) at t in [t0, t1]; `y` is resized.
  virtual void StateAt(double t, std::vector<double>& y) const = 0;
  // State at the step's end (exact, no interpolation).
  virtual const std::vector<double>& end_state() const = 0;
  // Positions z_0..z_N only (the first block of StateAt) at t in [t0, t1], written to
  // z[0..N]; a third of the cost of StateAt. The continuous extension is a polynomial of
  // degree 5 in (t - t0) / (t1 - t0).
  virtual void PositionsAt(double t, double* z) const = 0;
};

class StepObserver {
 public:
  virtual ~StepObserver() = default;
  // Called once with the initial state, then after every accepted step.
  virtual void OnStart(const std::vector<double>& y0) { (void)y0; }
  virtual void OnStep(const DenseStep& step) = 0;
  // Return true to stop the run early (reported as completed at the current time).
  virtual bool Done() const { return false; }
};

// Observes nothing; for runs whose result alone matters.
class NullObserver : public StepObserver {
 public:
  void OnStep(const DenseStep&) override {}
};

// Integrates `scenario` for `params` on [0, t_end] with options.integrator. Invalid input
// throws std::invalid_argument; numerical outcomes are in the result.
SimulationResult Simulate(const PlatoonParams& params, const Scenario& scenario, double t_end,
                          const SolverOptions& options, StepObserver& observer);

// Sample times 0, dt, 2 dt, ... up to t_end, plus t_end itself when it is not on the grid.
// Each time is k * dt (not a running sum), so the grid is reproducible.
std::vector<double> SampleTimes(double t_end, double dt);

// Calls `sink` with the state at each of `times` (increasing) as the integration passes them.
class Sampler : public StepObserver {
 public:
  using Sink = std::function<void(const StateView&)>;
  Sampler(const PlatoonParams& params, const Scenario& scenario, std::vector<double> times,
          Sink sink);
  void OnStart(const std::vector<double>& y0) override;
  void OnStep(const DenseStep& step) override;

 private:
  const PlatoonParams& params_;
  const Scenario& scenario_;
  std::vector<double> times_;
  std::size_t next_ = 0;
  Sink sink_;
  std::vector<double> buffer_;
};

}  // namespace platoon
