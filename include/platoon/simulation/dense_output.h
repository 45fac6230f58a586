#pragma once
// What an integration shows while it runs: the state at one time, the continuous extension of
// each accepted step, the observers that receive them, and sampling on a time grid.

#include <cstdint>
#include <functional>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"

namespace platoon {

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
