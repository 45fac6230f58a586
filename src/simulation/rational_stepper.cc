// The rational method's stepper: the Stepper subclass that runs the method's steps on the
// active window (error control, window growth, the switch to the error frame) and
// MakeRationalStepper.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "platoon/common/validation.h"
#include "platoon/common/zero_buffer.h"
#include "platoon/simulation/active_window.h"
#include "platoon/simulation/rational_integrator.h"
#include "platoon/simulation/stepper.h"
#include "family_rational_stepper.h"
#include "rational_constants.h"
#include "rational_dense_output.h"
#include "rational_error_dynamics.h"

namespace platoon {
namespace {

using rational_detail::Accumulate;
using rational_detail::Binomial;
using rational_detail::Clock;
using rational_detail::DynamicRows;
using rational_detail::ErrorDynamics;
using rational_detail::Frame;
using rational_detail::kPoles;
using rational_detail::RationalDenseStep;
using rational_detail::StepData;

// max_k |estimate_k| / (atol + rtol max(|q_k|, |q_next_k|)) over the window's rows of every
// block, where q is what the tolerances act on: the spacing errors on the path (u itself in the
// error frame, C - x in the relative one), the deviations from the mean on the ring. NaN
// propagates as a failure.
double ErrorNorm(const ActiveWindow& window, std::int64_t m, int blocks, bool errors, Clock now,
                 Clock then, const double* __restrict x, const double* __restrict next,
                 const double* __restrict estimate, const SolverOptions& options) {
  double worst = 0.0;
  bool finite = true;
  const double sign = errors ? 1.0 : -1.0;
  for (int blk = 0; blk < blocks; ++blk) {
    const double q0 = errors ? 0.0 : now.Block(blk), q1 = errors ? 0.0 : then.Block(blk);
    for (const VehicleRange& r : window.ranges()) {
      for (std::int64_t k = blk * m + r.first; k <= blk * m + r.last; ++k) {
        const double scale = options.atol + options.rtol * std::max(std::abs(q0 + sign * x[k]),
                                                                    std::abs(q1 + sign * next[k]));
        const double e = std::abs(estimate[k]) / scale;
        worst = e > worst ? e : worst;
        finite &= e <= HUGE_VAL;
      }
    }
  }
  return finite ? worst : HUGE_VAL;
}

// The rational method behind the driver's Stepper interface. The state it integrates is x of
// the Frame (relative or error frame on the path); state() and the dense steps show the
// user's y.
//
// The active window (path): x is its far value wherever the motion has not arrived (zero in
// the relative frame), but each implicit solve spreads values along the whole platoon,
// decaying geometrically away from the window (T(s) is a diagonally dominant M-matrix). The
// window's solves cut the rows beyond it off (x = far value there). What that changes is bounded by
// the cut-off coupling: with T_W the window's block, the full solution x differs on the window by
// T_W^{-1} T_{W,out} x_out, so
//   |delta x_top| <= |T_{hi,hi+1}| |x_top(hi + 1)| / min alpha_i,  alpha_i >= 1,
// and the lower blocks (x2 = r2 + s x_top, x1 = r1 + s x2) by s and s^2 times that; beyond
// the window the full solution decays, so |x_top(hi + 1)| is at most the computed edge value
// (which the cut moves by about half of it). Each step monitors
//   max(1, s^(order-1)) |T_{hi,hi+1}| max |x_top - far| over the two edge rows
// (likewise at the lower edge; far is the far value, zero in the relative frame) for every
// solve, and grows the window and repeats the step until it is at most
// kWindowTruncation (atol + rtol |far|) / sum_j |c_j|: the step's result then moves by less
// than kWindowTruncation of the error control's scale there, well inside its own tolerance.
// In the error frame the edge rows hold values of the size of the far value, whose rounding
// in the solve (about 16 eps |T_{hi,hi+1}| |far|) the full run has too; the monitor does not
// act below it. After every step the window keeps a margin (which doubles whenever a step had
// to repeat) beyond the last vehicle whose state differs from the far field by that level.
constexpr double kWindowTruncation = 1e-3;
constexpr std::int64_t kInitialMargin = 32;

class RationalStepper final : public Stepper {
 public:
  RationalStepper(const PlatoonParams& params, const Scenario& scenario,
                  const SolverOptions& options)
      : params_(params),
        scenario_(scenario),
        relative_(RelativeScenario(scenario)),
        options_(options),
        method_(RationalMethod::Get()),
        dynamics_(params),
        m_(params.vehicles()),
        blocks_(params.order),
        ring_(params.topology == Topology::kCircular),
        window_(ActiveWindow::Full(m_, ring_)),
        x_(Size()),
        f_(Size()),
        x_new_(Size()),
        f_new_(Size()),
        g0_(Size()),
        g1_(Size()),
        next_(Size()),
        estimate_(Size()),
        powers_{ZeroBuffer(Size()), ZeroBuffer(Size())},
        y_(scenario.InitialState(params)),
        yu_(Size()),
        yu_new_(Size()) {
    double sum_c = 0.0;
    for (const double c : method_.c) sum_c += std::abs(c);
    truncation_ = kWindowTruncation * options.atol / sum_c;
    frame_.ring = ring_;
    frame_.order = params.order;
    frame_.friction = params.friction;
    frame_.far = ScenarioFarField(scenario);
    frame_.scenario = &scenario_;
    for (std::int64_t i = 0; i < m_; ++i) {
      if (params.Vehicle(i).friction != params.friction) uniform_friction_ = false;
    }
    const bool driven = !ring_ && LeaderDrives(relative_);
    if (!ring_ && options.active_window && !(driven && params.leader_coupling != 0.0)) {
      // The vehicles that do not start in the far field, and the leader's neighbours.
      window_ = InitialSupport(params, y_, frame_.far, margin_);
      if (driven || window_.empty()) window_.Cover(1, margin_);
    }
    // While part of the platoon is in the far field the state relative to it is exactly zero
    // there; once the window holds every vehicle the error frame takes over, whose values
    // stay small however far the leader has gone (the relative state grows like z_0).
    if (!ring_ && !window_.full()) {
      frame_.errors = false;
      dynamics_.SetErrorFrame(false);
    }
    for (const VehicleRange& r : window_.ranges()) {
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t i = r.first; i <= r.last; ++i) yu_[b * m_ + i] = y_[b * m_ + i];
      }
    }
  }

  // The user's state: the initial one until the first step; after it, written on demand
  // from the window's part and the far field (O(N)).
  const std::vector<double>& state() const override {
    if (t_ > 0.0 && state_time_ != t_) {
      y_.assign(yu_.data(), yu_.data() + yu_.size());
      FillFarField(window_, frame_.far, t_, blocks_, y_.data());
      state_time_ = t_;
    }
    return y_;
  }

  // Steps and pulses of order 3 are jumps of z'' (those of order 2 constant forces of the
  // segment, ErrorDynamics::SetForces); BeginSegment follows and takes the new state into the
  // segment's frame. The disturbed vehicle joins the window.
  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) {
      if (!ring_) Grow(jump.index % m_, margin_);
      yu_[static_cast<std::size_t>(jump.index)] += jump.delta;
    }
  }

  // A new leader segment starts at t (Leader(t) reports its acceleration): new frame.
  void BeginSegment(double t) override {
    t_ = t;
    if (ring_) {
      // The ring's frame is the members' mean motion from t on (a jump moves it).
      frame_.base = t;
      for (int b = 0; b < params_.order; ++b) {
        double sum = 0.0;
        for (std::int64_t i = 0; i < m_; ++i) sum += yu_[b * m_ + i];
        frame_.mean0[b] = sum / static_cast<double>(m_);
      }
      // The closed-form mean with z'' decaying like e^{-a t} solves the ring only when every
      // member has the same friction; otherwise the frame carries the uniform motion alone
      // (an exact solution for any parameters, since L 1 = 0) and u the rest.
      if (!uniform_friction_) frame_.mean0[2] = 0.0;
    } else {
      frame_.a0 = scenario_.Leader(t).a;
      for (const Disturbance& d : relative_.disturbances) {
        if (d.Start() <= t) Grow(d.vehicle, margin_);
      }
    }
    // u = Sign (y - Offset) on the window, the far value in its ghosts.
    const VehicleRange rows = Rows();
    const double sign = frame_.Sign();
    for (int b = 0; b < blocks_; ++b) {
      const double offset = frame_.Offset(t, b);
      for (std::int64_t i = rows.first; i <= rows.last; ++i) {
        x_[b * m_ + i] = sign * (yu_[b * m_ + i] - offset);
      }
    }
    const Clock c = ClockAt(t);
    dynamics_.SetGhosts(x_.data(), rows.first, rows.last, c);
    dynamics_.SetForces(scenario_, t);
    Derivative(x_, f_, c);
  }

  Trial TryStep(double t, double h, double t_new) override {
    const double s = method_.gamma * h;
    double err = 0.0;
    for (;;) {
      const VehicleRange rows = Rows();
      dynamics_.ForcesAt(t);
      if (h != factored_h_ || rows.first != factored_.first || rows.last != factored_.last) {
        dynamics_.Factor(s, rows.first, rows.last);
        factored_h_ = h;
        factored_ = rows;
      }
      // next = sum_j c_j W^j u and the estimate, accumulated after each solve while the new
      // power is still in cache; the clock's powers (the far value of each) alongside.
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t k = b * m_ + rows.first; k <= b * m_ + rows.last; ++k) {
          next_[k] = 0.0;
          estimate_[k] = est_[0] * x_[k];
        }
      }
      Clock clock = ClockAt(t);
      const double* prev = x_.data();
      double edge = 0.0;
      for (int j = 1; j <= kPoles + 1; ++j) {
        double* cur = powers_[j % 2].data();
        clock = clock.Solve(s);
        dynamics_.NextForces(s);
        const bool in_solution = j <= kPoles;
        const double cj = in_solution ? method_.c[j - 1] : 0.0;
        double* next = in_solution ? next_.data() : nullptr;
        if (ring_ || !options_.fuse_passes) {
          dynamics_.Solve(prev, cur, clock);
          Accumulate(window_, m_, blocks_, cur, cj, est_[j], next, estimate_.data());
        } else {
          dynamics_.SolvePath(prev, cur, clock, cj, est_[j], next, estimate_.data());
        }
        edge = std::max(edge, EdgeRatio(cur, rows, s, clock));
        prev = cur;
      }
      solves_ += kPoles + 1;
      if (edge > 1.0 && !window_.full()) {
        // The cut-off part is not negligible: a wider window, and the step again.
        margin_ = std::min<std::int64_t>(2 * margin_, m_);
        const VehicleRange span = window_.span();
        if (dynamics_.cut_below() != 0.0) Grow(span.first, margin_);
        if (dynamics_.cut_above() != 0.0) Grow(span.last, margin_);
        ++window_repeats_;
        continue;
      }
      err = ErrorNorm(window_, m_, blocks_, frame_.errors, ClockAt(t), ClockAt(t_new), x_.data(),
                      next_.data(), estimate_.data(), options_);
      break;
    }
    if (!(err <= 1.0)) {  // also NaN
      rejected_last_ = true;
      return {false,
              h * (std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 7.0)) : 0.2)};
    }
    x_new_.swap(next_);
    const Clock c_new = ClockAt(t_new);
    dynamics_.ForcesAt(t_new);
    const VehicleRange rows = Rows();
    dynamics_.SetGhosts(x_new_.data(), rows.first, rows.last, c_new);
    Derivative(x_new_, f_new_, c_new);
    ToUser(t_new, x_new_, yu_new_);
    StepData data{t, t_new, &x_, &f_, &x_new_, &f_new_, &g0_, &g1_, ClockAt(t), c_new};
    step_.emplace(dynamics_, params_, scenario_, frame_, window_, data, yu_new_, end_);
    // Keep h when the controller asks for a small increase: the factors stay valid.
    double factor = err > 0 ? 0.9 * std::pow(err, -1.0 / 7.0) : 5.0;
    factor = std::clamp(factor, 0.2, rejected_last_ ? 1.0 : 5.0);
    if (factor >= 1.0 && factor <= 1.2) factor = 1.0;
    rejected_last_ = false;
    t_new_ = t_new;
    return {true, h * factor};
  }

  const DenseStep& step() const override { return *step_; }

  void Advance() override {
    x_.swap(x_new_);
    f_.swap(f_new_);
    yu_.swap(yu_new_);
    t_ = t_new_;
    if (window_.full()) return;
    // Keep the margin beyond the vehicles whose errors differ from the far field's by more
    // than the truncation level, and grow by a second margin at once, so that the factors
    // are rebuilt only every few steps.
    const Clock c = ClockAt(t_);
    std::array<double, 3> level{}, far{};
    for (int b = 0; b < blocks_; ++b) {
      level[b] = Level(std::abs(c.Block(b)));
      far[b] = frame_.errors ? c.Block(b) : 0.0;
    }
    const VehicleRange reached = window_.Extent([&](std::int64_t i) {
      if (i == 0) return false;
      for (int b = 0; b < blocks_; ++b) {
        if (std::abs(x_[b * m_ + i] - far[b]) > level[b]) return true;
      }
      return false;
    });
    if (reached.first < 0) return;
    const VehicleRange span = window_.span();
    if (reached.last + margin_ > span.last) Grow(reached.last, 2 * margin_);
    if (reached.first - margin_ < span.first) Grow(reached.first, 2 * margin_);
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kRational;
    stats.rhs_evaluations = evaluations_;
    stats.linear_solves = solves_;
  }

 private:
  std::size_t Size() const { return static_cast<std::size_t>(params_.state_size()); }

  // The rows the dynamics act on: the window's, without the path leader.
  VehicleRange Rows() const { return DynamicRows(window_, ring_, params_.n); }

  // The leader's motion relative to the far field at t, with the segment's acceleration
  // (also at the segment's end, where Leader() already reports the next one): the far value
  // of u on the path. Zero on the ring.
  Clock ClockAt(double t) const {
    if (ring_) return {};
    const LeaderState leader = relative_.Leader(t);
    return {leader.z, leader.v, frame_.a0};
  }

  // f = M u + B C on the window, and f's ghosts: the far value of u' = (C', C'', 0).
  void Derivative(const ZeroBuffer& u, ZeroBuffer& f, Clock c) {
    const VehicleRange rows = Rows();
    dynamics_.Apply(u.data(), f.data(), rows.first, rows.last, c, true);
    dynamics_.SetGhosts(f.data(), rows.first, rows.last, {c.v, c.a, 0.0});
    ++evaluations_;
  }

  // Grows the path's window to hold vehicle i with `margin` around it. The new vehicles are in
  // the far field at the current time: u = C, u' = C', and the user's state is the far field's.
  void Grow(std::int64_t i, std::int64_t margin) {
    const VehicleRange old = Rows();
    window_.Cover(i, margin);
    const VehicleRange rows = Rows();
    if (rows.first == old.first && rows.last == old.last) return;
    const Clock c = ClockAt(t_);
    const Clock dc{c.v, c.a, 0.0};
    const bool errors = frame_.errors;  // the relative frame's far field is zero
    const auto fill = [&](std::int64_t first, std::int64_t last) {
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t k = first; k <= last; ++k) {
          if (errors) {
            x_[b * m_ + k] = c.Block(b);
            f_[b * m_ + k] = dc.Block(b);
          }
          yu_[b * m_ + k] = frame_.far.Block(b, t_);
        }
      }
    };
    fill(rows.first, old.first - 1);
    fill(old.last + 1, rows.last);
    dynamics_.SetGhosts(x_.data(), rows.first, rows.last, c);
    dynamics_.SetGhosts(f_.data(), rows.first, rows.last, dc);
    if (window_.full() && !errors) SwitchToErrors();
  }

  // The window holds the whole platoon: from the relative frame to the error frame,
  // u = C - x and u' = C' - x' (the factors do not depend on the frame).
  void SwitchToErrors() {
    const Clock c = ClockAt(t_);
    const Clock dc{c.v, c.a, 0.0};
    for (int b = 0; b < blocks_; ++b) {
      for (std::int64_t i = 1; i < m_; ++i) {
        x_[b * m_ + i] = c.Block(b) - x_[b * m_ + i];
        f_[b * m_ + i] = dc.Block(b) - f_[b * m_ + i];
      }
    }
    frame_.errors = true;
    dynamics_.SetErrorFrame(true);
  }

  // The monitored bound on what the window's cut changes in this solve (see above), from the
  // edge rows' deviation from the far value c, as a fraction of what is allowed: the
  // truncation level, or the rounding of the solve at the edge, where u is the far value and
  // the rows' differences of it (|u| ~ |c_z| + s |c_v| + s^2 |c_a|) carry about eps |u| each;
  // a cut below that rounding is indistinguishable from the full run's own.
  double EdgeRatio(const double* x, VehicleRange rows, double s, Clock c) const {
    if (window_.full()) return 0.0;
    const double* top = x + dynamics_.top_block() * m_;
    const double far = frame_.errors ? c.Block(dynamics_.top_block()) : 0.0;
    const double lift = std::max(1.0, params_.order == 3 ? s * s : s);
    const double size = std::abs(c.z) + s * std::abs(c.v) + s * s * std::abs(c.a);
    constexpr double kEps = 2.220446049250313e-16;
    double ratio = 0.0;
    const auto check = [&](double cut, std::int64_t first, std::int64_t last) {
      if (cut == 0.0) return;
      const double limit = std::max(Level(size), frame_.errors ? 16.0 * kEps * cut * size : 0.0);
      for (std::int64_t i = first; i <= last; ++i)
        ratio = std::max(ratio, lift * cut * std::abs(top[i] - far) / limit);
    };
    check(std::abs(dynamics_.cut_above()), std::max(rows.first, rows.last - 1), rows.last);
    check(std::abs(dynamics_.cut_below()), rows.first, std::min(rows.last, rows.first + 1));
    return ratio;
  }

  // The truncation level for values of size `size`: kWindowTruncation of the error
  // control's scale atol + rtol |u|, shared among the step's powers.
  double Level(double size) const {
    return truncation_ * (1.0 + options_.rtol / options_.atol * size);
  }

  // The user's state at t on the window (and the path leader) from u.
  void ToUser(double t, const ZeroBuffer& u, ZeroBuffer& y) const {
    const double sign = frame_.Sign();
    for (int b = 0; b < blocks_; ++b) {
      const double offset = frame_.Offset(t, b);
      for (const VehicleRange& r : window_.ranges()) {
        for (std::int64_t i = r.first; i <= r.last; ++i) {
          y[b * m_ + i] = offset + sign * u[b * m_ + i];
        }
      }
    }
    if (!ring_) {
      const LeaderState leader = scenario_.Leader(t);
      y[0] = leader.z;
      y[m_] = leader.v;
      if (params_.order == 3) y[2 * m_] = frame_.a0;
    }
  }

  const PlatoonParams params_;
  const Scenario& scenario_;
  const Scenario relative_;
  const SolverOptions options_;
  const RationalMethod& method_;
  ErrorDynamics dynamics_;
  std::int64_t m_;
  int blocks_;
  bool ring_;
  ActiveWindow window_;
  std::int64_t margin_ = kInitialMargin;
  double truncation_ = 0.0;
  ZeroBuffer x_, f_, x_new_, f_new_, g0_, g1_, next_, estimate_;
  // The powers W^j u, j = 1..7, alternate between two buffers.
  std::array<ZeroBuffer, 2> powers_;
  mutable std::vector<double> y_;  // the user's state (state())
  mutable double state_time_ = 0.0;
  // The user's state at the current time and at the end of the step tried, on the window.
  ZeroBuffer yu_, yu_new_;
  std::vector<double> end_;  // the full end state, on demand
  // The error estimate's weights (RationalMethod::error_weights).
  const std::array<double, kPoles + 2>& est_ = method_.error_weights;
  Frame frame_;
  double t_ = 0.0, t_new_ = 0.0;
  double factored_h_ = -1.0;
  VehicleRange factored_{0, -1};
  bool rejected_last_ = false;
  bool uniform_friction_ = true;
  std::optional<RationalDenseStep> step_;
  std::int64_t evaluations_ = 0, solves_ = 0, window_repeats_ = 0;
};

}  // namespace

void RequireRationalScenario(const Scenario& scenario) {
  if (scenario.kind == ScenarioKind::kPositions) {
    ThrowInvalid("integrator", "\"rational\"",
                 "solves segments of constant leader acceleration; the spline leader of "
                 "scenario \"positions\" needs \"dopri5\"");
  }
  for (const Disturbance& d : scenario.disturbances) {
    if (d.kind == DisturbanceKind::kSamples) {
      ThrowInvalid("integrator", "\"rational\"",
                   "carries step, pulse and sine forces only; a sampled disturbance needs "
                   "\"dopri5\"");
    }
  }
}

std::unique_ptr<Stepper> MakeRationalStepper(const PlatoonParams& params, const Scenario& scenario,
                                             const SolverOptions& options) {
  RequireRationalScenario(scenario);
  if (!params.paper_member()) {
    // The family's other members: the full linear system in the user's frame.
    if (!RationalIntegratorApplies(params, scenario)) {
      ThrowInvalid("integrator", "\"rational\"",
                   "covers the model family's members other than the paper's on the path "
                   "without disturbances only; use \"dopri5\"");
    }
    if (!RationalIntegratorAccurate(params, scenario, options)) {
      const double decades = RationalFamilyNonNormality(params);
      ThrowInvalid(
          "integrator", "\"rational\"",
          std::isfinite(decades)
              ? fmt::format("is not accurate on this path: it is strongly non-normal (the "
                            "similarity that symmetrizes its coupling has condition 1e{:.1f} > "
                            "1e{:.0f}), so the method's rounding may grow along the platoon "
                            "whatever the tolerance; use \"dopri5\"",
                            decades, kNonNormalDecades)
              : std::string("is not accurate on this path: some rows read only the vehicles "
                            "ahead and others both ways (rho_x or rho_v zero for some "
                            "vehicles only, or 1), so no diagonal similarity symmetrizes its "
                            "coupling and the method's rounding may grow along the platoon; "
                            "use \"dopri5\""));
    }
    return rational_detail::MakeFamilyRationalStepper(params, scenario, options);
  }
  if (!RationalIntegratorApplies(params, scenario)) {
    ThrowInvalid("integrator", "\"rational\"",
                 "needs friction, gx, gv >= 0 for every vehicle; use \"dopri5\"");
  }
  if (RationalNonNormalUnstable(params)) {
    ThrowInvalid("integrator", "\"rational\"",
                 fmt::format("is not accurate on this path: it is strongly non-normal (the "
                             "similarity that symmetrizes Lx has condition 1e{:.1f} > 1e{:.0f}) "
                             "and its symbol has a root with real part {} > 0, so the method's "
                             "rounding grows along the platoon whatever the tolerance; use "
                             "\"dopri5\"",
                             RationalNonNormality(params), kNonNormalDecades,
                             FormatNumber(RationalSymbolAbscissa(params))));
  }
  if (!RationalIntegratorAccurate(params, scenario, options)) {
    const double offset = RationalSteadyOffset(params, scenario);
    ThrowInvalid("integrator", "\"rational\"",
                 fmt::format("cannot meet atol = {}: under the leader's acceleration the steady "
                             "spacing errors reach {} m, so the path amplifies the method's "
                             "rounding to about {} m (rho_x > 1/2 makes them grow "
                             "geometrically with N); use \"dopri5\"",
                             FormatNumber(options.atol), FormatNumber(offset),
                             FormatNumber(kRationalOffsetRounding * offset)));
  }
  return std::make_unique<RationalStepper>(params, scenario, options);
}

}  // namespace platoon
