#pragma once
// What an integration shows while it runs: the state at one time, the continuous extension of
// each accepted step, the observers that receive them, and sampling on a time grid.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <vector>

#include "platoon/common/zero_buffer.h"
#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/active_window.h"

namespace platoon {

// Read access to the state of all vehicles at one time, in the user's quantities. With an
// active window, y need only hold the window's vehicles: the others read the far field.
class StateView {
 public:
  StateView(const PlatoonParams& params, const Scenario& scenario, double t, const double* y);
  StateView(const PlatoonParams& params, const Scenario& scenario, double t, const double* y,
            const ActiveWindow& window, FarField far);
  double t() const { return t_; }
  double z(std::int64_t i) const { return i == 0 ? z0_ : Far(i) ? far_z_ : y_[i]; }
  double e(std::int64_t i) const { return z0_ - z(i); }  // spacing error z_0 - z_i
  double x(std::int64_t i) const { return z(i) - static_cast<double>(i) * spacing_; }
  double v(std::int64_t i) const { return i == 0 ? v0_ : Far(i) ? far_v_ : y_[m_ + i]; }
  // Order 3 only: the acceleration z_i'' (acc_i of model/family.h; the far field's is 0).
  double a(std::int64_t i) const { return i == 0 ? a0_ : Far(i) ? 0.0 : y_[2 * m_ + i]; }
  // The gap error to the predecessor, g_i1 = x_{i-1} - x_i - d - h v_i, for followers i >= 1 of
  // the path (model/family.h).
  double g(std::int64_t i) const { return z(i - 1) - z(i) - headway_ * v(i); }

 private:
  bool Far(std::int64_t i) const { return window_ != nullptr && !window_->Contains(i); }
  double t_;
  const double* y_;
  std::int64_t m_;
  double z0_, v0_, a0_ = 0.0;
  double spacing_, headway_;
  const ActiveWindow* window_ = nullptr;
  double far_z_ = 0.0, far_v_ = 0.0;
};

// The continuous extension of one accepted step [t0, t1].
class DenseStep {
 public:
  virtual ~DenseStep() = default;
  virtual double t0() const = 0;
  virtual double t1() const = 0;
  // The vehicles whose state the integrator computed on this step (active_window.h); every
  // other follower is in far_field() throughout the step. The path leader is the scenario's.
  virtual const ActiveWindow& window() const = 0;
  virtual FarField far_field() const = 0;
  // The number of blocks of the state (the model's order): z, z'[, z''].
  virtual int blocks() const = 0;
  // Full state (blocks of N+1 as in SystemMatrix) at t in [t0, t1]; `y` is resized.
  void StateAt(double t, std::vector<double>& y) const;
  // The same for the window's vehicles alone: writes their entries of every block of y (which
  // holds blocks() x (N+1) values), and the path leader's; the other entries keep what they
  // held. O(window) instead of O(N).
  virtual void WindowStateAt(double t, double* y) const = 0;
  // State at the step's end (exact, no interpolation).
  virtual const std::vector<double>& end_state() const = 0;
  // The same, valid on the window's vehicles and the path leader (the rest may be stale).
  virtual const double* window_end_state() const = 0;
  // Positions z_0..z_N only (the first block of StateAt) at t in [t0, t1], written to
  // z[0..N]; a third of the cost of StateAt. The continuous extension is a polynomial of
  // degree 5 in (t - t0) / (t1 - t0).
  void PositionsAt(double t, double* z) const;
  // The same for the window's vehicles (and the path leader) alone.
  virtual void WindowPositionsAt(double t, double* z) const = 0;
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

// The times at which a run is sampled, in increasing order. The regular grid is 0, dt, 2 dt,
// ... up to t_end, plus t_end itself when it is not on the grid; each time is k * dt (not a
// running sum), so the grid is reproducible, and it is generated on demand, never stored, so
// that 10^9 samples cost no memory. An explicit list is kept as given.
class SampleGrid {
 public:
  // The regular grid. Throws std::invalid_argument unless t_end, dt > 0 and the grid has at
  // most 2^53 times (beyond that k * dt no longer names distinct instants).
  static SampleGrid Regular(double t_end, double dt);
  // An explicit, non-empty, increasing list of times >= 0 (so that {0.0, 10.0} is a list).
  SampleGrid(std::vector<double> times);           // NOLINT: a list of times is a grid
  SampleGrid(std::initializer_list<double> times)  // NOLINT
      : SampleGrid(std::vector<double>(times)) {}

  std::size_t size() const {
    return list_.empty() ? static_cast<std::size_t>(size_) : list_.size();
  }
  double operator[](std::size_t k) const {
    if (!list_.empty()) return list_[k];
    return k + 1 < static_cast<std::size_t>(size_) || !tail_
               ? std::min(static_cast<double>(k) * dt_, t_end_)
               : t_end_;
  }
  double back() const { return (*this)[size() - 1]; }

 private:
  double t_end_ = 0.0, dt_ = 0.0;
  std::int64_t size_ = 0;  // regular grid: the number of times, t_end included
  bool tail_ = false;      // regular grid: t_end is not a multiple of dt and comes last
  std::vector<double> list_;

  SampleGrid() = default;
};

// The regular grid of `t_end` and `dt` (SampleGrid::Regular).
inline SampleGrid SampleTimes(double t_end, double dt) { return SampleGrid::Regular(t_end, dt); }

// Calls `sink` with the state at each of `times` (increasing) as the integration passes them.
class Sampler : public StepObserver {
 public:
  using Sink = std::function<void(const StateView&)>;
  Sampler(const PlatoonParams& params, const Scenario& scenario, SampleGrid times, Sink sink);
  void OnStart(const std::vector<double>& y0) override;
  void OnStep(const DenseStep& step) override;

 private:
  const PlatoonParams& params_;
  const Scenario& scenario_;
  SampleGrid times_;
  std::size_t next_ = 0;
  Sink sink_;
  ZeroBuffer buffer_;  // the window's state at a sample time
};

}  // namespace platoon
