// The reference integrator: Boost.Odeint's Dormand-Prince 5(4) pair in odeint's controlled
// stepper, on PlatoonRhs.

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <boost/range/iterator_range.hpp>

#include "platoon/simulation/platoon_rhs.h"
#include "platoon/simulation/stepper.h"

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
  Dopri5DenseStep(const Dopri5& stepper, const State& y0, const State& f0, const State& y1,
                  const State& f1, int blocks)
      : stepper_(stepper), y0_(y0), f0_(f0), y1_(y1), f1_(f1), blocks_(blocks) {}
  void Set(double t0, double t1) {
    t0_ = t0;
    t1_ = t1;
  }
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
  double t0_ = 0.0, t1_ = 0.0;
  int blocks_;
};

class Dopri5Stepper final : public Stepper {
 public:
  Dopri5Stepper(const PlatoonParams& params, const Scenario& scenario,
                const SolverOptions& options)
      : rhs_(params, scenario),
        // a_dxdt = 0: the usual scale atol + rtol |y_i| (as in Hairer's codes and scipy).
        controlled_(ErrorChecker(options.atol, options.rtol, 1.0, 0.0)),
        y_(scenario.InitialState(params)),
        f_(y_.size()),
        y_new_(y_.size()),
        f_new_(y_.size()),
        dense_(controlled_.stepper(), y_, f_, y_new_, f_new_, params.order) {}

  const std::vector<double>& state() const override { return y_; }

  // The leader's acceleration, a disturbance or the state may have jumped: restart the
  // first-same-as-last derivative.
  void BeginSegment(double t) override {
    rhs_.BeginSegment(t);
    Evaluate(y_, f_, t);
  }

  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) y_[static_cast<std::size_t>(jump.index)] += jump.delta;
  }

  Trial TryStep(double t, double h, double t_new) override {
    double h_try = h;
    double t_try = t;
    const auto system = [this](const State& y, State& dydt, double time) {
      Evaluate(y, dydt, time);
    };
    if (controlled_.try_step(system, y_, f_, t_try, y_new_, f_new_, h_try) == odeint::fail) {
      return {false, h_try};
    }
    dense_.Set(t, t_new);
    return {true, h_try};
  }

  const DenseStep& step() const override { return dense_; }

  void Advance() override {
    std::swap(y_, y_new_);
    std::swap(f_, f_new_);
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kDopri5;
    stats.rhs_evaluations = evaluations_;
  }

 private:
  void Evaluate(const State& y, State& dydt, double t) {
    ++evaluations_;
    rhs_.Evaluate(y.data(), dydt.data(), t);
  }

  PlatoonRhs rhs_;
  Controlled controlled_;
  State y_, f_, y_new_, f_new_;
  Dopri5DenseStep dense_;  // refers to the buffers above, which swap but never move
  std::int64_t evaluations_ = 0;
};

}  // namespace

std::unique_ptr<Stepper> MakeDopri5Stepper(const PlatoonParams& params, const Scenario& scenario,
                                           const SolverOptions& options) {
  return std::make_unique<Dopri5Stepper>(params, scenario, options);
}

}  // namespace platoon
