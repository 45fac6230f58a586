// The reference integrator: Boost.Odeint's Dormand-Prince 5(4) pair in odeint's controlled
// stepper, on PlatoonRhs, restricted to the active window by the algebra it runs with.
//
// Why the window is exact: the state outside the window is exactly zero (the relative
// scenario's far field, active_window.h), and a stage of an explicit method spreads the
// support of the state by one vehicle (row i reads i - 1, i, i + 1). A step of dopri5 has
// seven evaluations (six stages and the first-same-as-last one), so while the window holds
// every nonzero entry and every source row (the driven leader's rows 0 and 1, a disturbed
// vehicle, every row under leader coupling) with kMargin = 7 vehicles to spare, every value
// the full-state run computes outside the window is +0 and every value inside is computed by
// the same operations on the same operands: the result is bitwise that of the full run. After
// each step the window grows to keep the margin around the new support.

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <boost/range/iterator_range.hpp>

#include "platoon/simulation/active_window.h"
#include "platoon/simulation/platoon_rhs.h"
#include "platoon/simulation/stepper.h"

namespace platoon {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;
constexpr std::int64_t kMargin = 7;

// odeint's algebra over the active window: each operation applies to the window's entries of
// every block of its sequences (a sequence of length m, such as the positions block, has one
// block), in the order of range_algebra; nothing else is read or written.
struct WindowAlgebra {
  const std::int64_t* m = nullptr;
  const ActiveWindow* window = nullptr;

  template <class Op, class S1, class... S>
  void Each(Op op, S1& s1, S&... s) const {
    const auto blocks = static_cast<std::int64_t>(boost::size(s1)) / *m;
    Run(op, blocks, boost::begin(s1), boost::begin(s)...);
  }
  template <class Op, class... It>
  void Run(Op& op, std::int64_t blocks, It... it) const {
    for (std::int64_t b = 0; b < blocks; ++b) {
      for (const VehicleRange& r : window->ranges()) {
        for (std::int64_t k = b * *m + r.first; k <= b * *m + r.last; ++k) op(it[k]...);
      }
    }
  }
  template <class S1, class Op>
  void for_each1(S1& s1, Op op) const {
    Each(op, s1);
  }
  template <class S1, class S2, class Op>
  void for_each2(S1& s1, S2& s2, Op op) const {
    Each(op, s1, s2);
  }
  template <class S1, class S2, class S3, class Op>
  void for_each3(S1& s1, S2& s2, S3& s3, Op op) const {
    Each(op, s1, s2, s3);
  }
  template <class S1, class S2, class S3, class S4, class Op>
  void for_each4(S1& s1, S2& s2, S3& s3, S4& s4, Op op) const {
    Each(op, s1, s2, s3, s4);
  }
  template <class S1, class S2, class S3, class S4, class S5, class Op>
  void for_each5(S1& s1, S2& s2, S3& s3, S4& s4, S5& s5, Op op) const {
    Each(op, s1, s2, s3, s4, s5);
  }
  template <class S1, class S2, class S3, class S4, class S5, class S6, class Op>
  void for_each6(S1& s1, S2& s2, S3& s3, S4& s4, S5& s5, S6& s6, Op op) const {
    Each(op, s1, s2, s3, s4, s5, s6);
  }
  template <class S1, class S2, class S3, class S4, class S5, class S6, class S7, class Op>
  void for_each7(S1& s1, S2& s2, S3& s3, S4& s4, S5& s5, S6& s6, S7& s7, Op op) const {
    Each(op, s1, s2, s3, s4, s5, s6, s7);
  }
  template <class S1, class S2, class S3, class S4, class S5, class S6, class S7, class S8,
            class Op>
  void for_each8(S1& s1, S2& s2, S3& s3, S4& s4, S5& s5, S6& s6, S7& s7, S8& s8, Op op) const {
    Each(op, s1, s2, s3, s4, s5, s6, s7, s8);
  }
  template <class S>
  double norm_inf(const S& s) const {
    double worst = 0.0;
    Each([&worst](double x) { worst = std::max(worst, std::abs(x)); }, s);
    return worst;
  }
};

using Dopri5 = odeint::runge_kutta_dopri5<State, double, State, double, WindowAlgebra>;
using ErrorChecker =
    odeint::default_error_checker<double, WindowAlgebra, odeint::default_operations>;
using Controlled = odeint::controlled_runge_kutta<Dopri5, ErrorChecker>;

// The relative state's window and far field, seen in the user's quantities.
struct Frame {
  const ActiveWindow* window = nullptr;
  FarField far;
  const Scenario* scenario = nullptr;  // the relative one (path leader)
  bool path = true;

  // Window rows of blocks 0..1 of `y` (relative) to the user's, in place; the path leader's
  // entries too.
  void ToUser(double t, std::int64_t m, int blocks, double* y) const {
    if (far.velocity == 0.0) return;
    for (int b = 0; b < std::min(blocks, 2); ++b) {
      const double offset = far.Block(b, t);
      for (const VehicleRange& r : window->ranges()) {
        for (std::int64_t i = r.first; i <= r.last; ++i) y[b * m + i] += offset;
      }
      if (path && !window->Contains(0)) y[b * m] += offset;
    }
  }
};

class Dopri5DenseStep final : public DenseStep {
 public:
  Dopri5DenseStep(const Dopri5& stepper, const State& y0, const State& f0, const State& y1,
                  const State& f1, int blocks, const Frame& frame)
      : stepper_(stepper),
        y0_(y0),
        f0_(f0),
        y1_(y1),
        f1_(f1),
        blocks_(blocks),
        m_(static_cast<std::int64_t>(y1.size()) / blocks),
        frame_(frame) {}
  void Set(double t0, double t1) {
    t0_ = t0;
    t1_ = t1;
    user_end_ = false;
    user_window_end_ = false;
  }
  double t0() const override { return t0_; }
  double t1() const override { return t1_; }
  const ActiveWindow& window() const override { return *frame_.window; }
  FarField far_field() const override { return frame_.far; }

  int blocks() const override { return blocks_; }
  const std::vector<double>& end_state() const override {
    if (frame_.far.velocity == 0.0) return y1_;
    if (!user_end_) {
      StateAt(t1_, end_);
      user_end_ = true;
    }
    return end_;
  }
  const double* window_end_state() const override {
    if (frame_.far.velocity == 0.0) return y1_.data();
    if (!user_window_end_) {
      window_end_.resize(y1_.size());
      WindowStateAt(t1_, window_end_.data());
      user_window_end_ = true;
    }
    return window_end_.data();
  }

  void WindowStateAt(double t, double* y) const override {
    boost::iterator_range<double*> out(y, y + y1_.size());
    const WindowAlgebra& algebra = const_cast<Dopri5&>(stepper_).algebra();
    if (t >= t1_ || t <= t0_) {
      const State& from = t >= t1_ ? y1_ : y0_;
      algebra.for_each2(out, from, [](double& o, double in) { o = in; });
      CopyLeader(from, y);
    } else {
      stepper_.calc_state(t, out, y0_, f0_, t0_, y1_, f1_, t1_);
      if (!frame_.window->Contains(0)) CopyLeader(y1_, y);  // at rest: constant
    }
    frame_.ToUser(t, m_, blocks_, y);
  }
  void WindowPositionsAt(double t, double* z) const override {
    // range_algebra iterates over the output range's length, so a range over the first
    // block evaluates the continuous extension for the positions alone.
    boost::iterator_range<double*> out(z, z + m_);
    if (t >= t1_ || t <= t0_) {
      const State& from = t >= t1_ ? y1_ : y0_;
      const_cast<Dopri5&>(stepper_).algebra().for_each2(out, from,
                                                        [](double& o, double in) { o = in; });
      z[0] = from[0];
    } else {
      stepper_.calc_state(t, out, y0_, f0_, t0_, y1_, f1_, t1_);
      if (!frame_.window->Contains(0)) z[0] = y1_[0];
    }
    frame_.ToUser(t, m_, 1, z);
  }

 private:
  // The path leader outside the window is at rest: its entries do not change.
  void CopyLeader(const State& from, double* y) const {
    if (!frame_.path || frame_.window->Contains(0)) return;
    for (int b = 0; b < blocks_; ++b) y[b * m_] = from[b * m_];
  }

  const Dopri5& stepper_;
  const State& y0_;
  const State& f0_;
  const State& y1_;
  const State& f1_;
  double t0_ = 0.0, t1_ = 0.0;
  int blocks_;
  std::int64_t m_;
  const Frame& frame_;
  mutable State end_, window_end_;  // the user's end state when the far field moves
  mutable bool user_end_ = false, user_window_end_ = false;
};

class Dopri5Stepper final : public Stepper {
 public:
  Dopri5Stepper(const PlatoonParams& params, const Scenario& scenario, const SolverOptions& options)
      : relative_(params.paper_member() ? RelativeScenario(scenario) : scenario),
        rhs_(params, relative_),
        m_(params.vehicles()),
        path_(params.topology == Topology::kPath),
        window_(ActiveWindow::Full(m_, !path_)),
        // a_dxdt = 0: the usual scale atol + rtol |y_i| (as in Hairer's codes and scipy).
        controlled_(ErrorChecker(options.atol, options.rtol, 1.0, 0.0),
                    odeint::default_step_adjuster<double, double>(),
                    Dopri5(WindowAlgebra{&m_, &window_})),
        y_(relative_.InitialState(params)),
        user_y_(scenario.InitialState(params)),
        f_(y_.size()),
        y_new_(y_.size()),
        f_new_(y_.size()),
        dense_(controlled_.stepper(), y_, f_, y_new_, f_new_, params.blocks(), frame_) {
    frame_.window = &window_;
    // The far field and the window rest on the paper member's invariance under a uniform
    // motion; a headway's gaps depend on the velocities themselves, so the family's other
    // members integrate every vehicle in the user's frame.
    frame_.far = params.paper_member() ? ScenarioFarField(scenario) : FarField{};
    frame_.scenario = &relative_;
    frame_.path = path_;
    const bool driven = path_ && LeaderDrives(relative_);
    if (options.active_window && params.paper_member() &&
        !(driven && params.leader_coupling != 0.0)) {
      window_ = InitialSupport(params, y_, FarField{}, kMargin);
      if (driven) window_.Cover(0, kMargin + 1);
    }
  }

  const std::vector<double>& state() const override { return user_y_; }

  // The leader's acceleration, a disturbance or the state may have jumped: restart the
  // first-same-as-last derivative. A disturbance acts from its start on, so its vehicle
  // joins the window.
  void BeginSegment(double t) override {
    for (const Disturbance& d : relative_.disturbances) {
      if (d.Start() <= t) window_.Cover(d.vehicle, kMargin);
    }
    rhs_.BeginSegment(t);
    Evaluate(y_, f_, t);
  }

  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) {
      window_.Cover(jump.index % m_, kMargin);
      y_[static_cast<std::size_t>(jump.index)] += jump.delta;
    }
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
    if (window_.full()) return;
    // Keep kMargin vehicles around the new support (the FSAL derivative is one wider).
    const int blocks = static_cast<int>(y_.size() / static_cast<std::size_t>(m_));
    const VehicleRange s = window_.Extent([&](std::int64_t i) {
      for (int b = 0; b < blocks; ++b) {
        if (y_[b * m_ + i] != 0.0) return true;
      }
      return false;
    });
    if (s.first >= 0) {
      window_.Cover(s.first, kMargin);
      window_.Cover(s.last, kMargin);
    }
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kDopri5;
    stats.rhs_evaluations = evaluations_;
  }

 private:
  void Evaluate(const State& y, State& dydt, double t) {
    ++evaluations_;
    for (const VehicleRange& r : window_.ranges()) {
      rhs_.EvaluateRows(y.data(), dydt.data(), t, r.first, r.last);
    }
  }

  Scenario relative_;
  PlatoonRhs rhs_;
  std::int64_t m_;
  bool path_;
  ActiveWindow window_;
  Frame frame_;
  Controlled controlled_;
  State y_;
  State user_y_;  // the user's initial state
  State f_, y_new_, f_new_;
  Dopri5DenseStep dense_;  // refers to the buffers above, which swap but never move
  std::int64_t evaluations_ = 0;
};

}  // namespace

std::unique_ptr<Stepper> MakeDopri5Stepper(const PlatoonParams& params, const Scenario& scenario,
                                           const SolverOptions& options) {
  return std::make_unique<Dopri5Stepper>(params, scenario, options);
}

}  // namespace platoon
