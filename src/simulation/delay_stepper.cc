// The delayed platoon's integrator (delay_integrator.h): Dormand-Prince 5(4) by the method of
// steps, the right-hand side assembled once from FamilyModel::VisitDelayed as sparse rows whose
// entries carry their delay, so each evaluation is O(nonzeros): one history lookup per distinct
// delay per stage (a binary search over the steps kept), then one interpolation per delayed
// entry.

#include <algorithm>
#include <cmath>
#include <limits>

#include "platoon/common/validation.h"
#include "platoon/model/family.h"
#include "platoon/simulation/delay_integrator.h"
#include "platoon/simulation/stepper.h"
#include "delay_history.h"

namespace platoon {
namespace {

using delay_detail::DelayHistory;
using delay_detail::HistoryStep;
using delay_detail::Interpolate;

// The Dormand-Prince 5(4) tableau (Dormand and Prince 1980), as in Boost.Odeint's
// runge_kutta_dopri5, and the coefficients of its continuous extension (Hairer's DOPRI5).
constexpr double kC[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
constexpr double kA[7][6] = {
    {},
    {1.0 / 5},
    {3.0 / 40, 9.0 / 40},
    {44.0 / 45, -56.0 / 15, 32.0 / 9},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
    {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
// b - b*: the embedded error estimate.
constexpr double kE[7] = {71.0 / 57600,      0.0,         -71.0 / 16695, 71.0 / 1920,
                          -17253.0 / 339200, 22.0 / 525, -1.0 / 40};
constexpr double kD[7] = {-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
                          -10690763975.0 / 1880347072.0,  701980252875.0 / 199316789632.0,
                          -1453857185.0 / 822651844.0,   69997945.0 / 29380423.0};

// One entry of the delay equation in the state's layout (blocks of N+1): the value of column
// `col` (or, for col < 0, the leader's quantity -1 - col: z, z', z'') at t - delays[id].
struct Entry {
  std::int64_t col = 0;
  double value = 0.0;
  std::int32_t id = 0;  // 0: undelayed
};

class DelayDenseStep final : public DenseStep {
 public:
  DelayDenseStep(std::int64_t m, int blocks) : window_(ActiveWindow::Full(m, false)), blocks_(blocks) {}
  void Set(double t0, double t1, const HistoryStep* coeffs, const std::vector<double>* y1) {
    t0_ = t0;
    t1_ = t1;
    coeffs_ = coeffs;
    y1_ = y1;
  }
  double t0() const override { return t0_; }
  double t1() const override { return t1_; }
  const ActiveWindow& window() const override { return window_; }
  FarField far_field() const override { return {}; }
  int blocks() const override { return blocks_; }
  const std::vector<double>& end_state() const override { return *y1_; }
  const double* window_end_state() const override { return y1_->data(); }
  void WindowStateAt(double t, double* y) const override { Fill(t, y, y1_->size()); }
  void WindowPositionsAt(double t, double* z) const override {
    Fill(t, z, static_cast<std::size_t>(window_.vehicles()));
  }

 private:
  void Fill(double t, double* y, std::size_t count) const {
    if (t >= t1_) {
      std::copy(y1_->begin(), y1_->begin() + static_cast<std::ptrdiff_t>(count), y);
      return;
    }
    const double theta = t <= t0_ ? 0.0 : (t - t0_) / (t1_ - t0_);
    const double* c = coeffs_->c.data();
    for (std::size_t k = 0; k < count; ++k) y[k] = Interpolate(c + 5 * k, theta);
  }
  ActiveWindow window_;
  int blocks_;
  double t0_ = 0.0, t1_ = 0.0;
  const HistoryStep* coeffs_ = nullptr;
  const std::vector<double>* y1_ = nullptr;
};

class DelayStepper final : public Stepper {
 public:
  DelayStepper(const PlatoonParams& params, const Scenario& scenario, const SolverOptions& options)
      : params_(params),
        scenario_(scenario),
        options_(options),
        m_(params.vehicles()),
        size_(static_cast<std::size_t>(params.state_size())),
        y_(scenario.InitialState(params)),
        dense_(m_, params.blocks()) {
    ValidateDelayHistory(params);
    Assemble();
    y0_ = y_;
    // Before 0: z_i(s) = z_i(0) + v_i(0) s, v_i(0), and zero acceleration and U.
    // The leader step's impulse reaches U_1 through F_0(t - theta_c): the jump of U_1 that the
    // initial state holds happens at theta_c_1 instead.
    if (params.feedforward) {
      const double comm = params.Vehicle(1).comm_delay;
      const auto u1 = static_cast<std::size_t>(3 * m_ + 1);
      if (comm > 0 && y_[u1] != 0.0) {
        feed_jump_ = y_[u1];
        feed_jump_time_ = comm;
        y_[u1] = 0.0;
        y0_[u1] = 0.0;
      }
    }
    history_.Reset(size_, delays_.back());
    for (auto* k : {&k_[0], &k_[1], &k_[2], &k_[3], &k_[4], &k_[5], &k_[6]}) k->assign(size_, 0.0);
    stage_.assign(size_, 0.0);
    y_new_.assign(size_, 0.0);
    points_.resize(delays_.size());
    BuildStart();
    leader_.resize(delays_.size());
    top_ = (params.order - 1) * m_;
  }

  const std::vector<double>& state() const override { return y_; }
  double max_step() const override { return delays_.size() > 1 ? delays_[1] : HUGE_VAL; }

  void BeginSegment(double t) override {
    if (feed_jump_ != 0.0 && t == feed_jump_time_) {
      y_[static_cast<std::size_t>(3 * m_ + 1)] += feed_jump_;
    }
    segment_ = t;
    Evaluate(y_, k_[0], t, false);
  }

  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) y_[static_cast<std::size_t>(jump.index)] += jump.delta;
  }

  Trial TryStep(double t, double h, double t_new) override {
    for (int s = 1; s < 7; ++s) {
      for (std::size_t k = 0; k < size_; ++k) {
        double sum = 0.0;
        for (int j = 0; j < s; ++j) sum += kA[s][j] * k_[j][k];
        stage_[k] = y_[k] + h * sum;
      }
      const double ts = s >= 5 ? t_new : t + kC[s] * h;
      if (s == 6) {
        y_new_.swap(stage_);
        Evaluate(y_new_, k_[6], ts, true);
      } else {
        Evaluate(stage_, k_[s], ts, true);
      }
    }
    double err = 0.0;
    for (std::size_t k = 0; k < size_; ++k) {
      double e = 0.0;
      for (int j = 0; j < 7; ++j) e += kE[j] * k_[j][k];
      const double scale =
          options_.atol + options_.rtol * std::max(std::abs(y_[k]), std::abs(y_new_[k]));
      err = std::max(err, std::abs(h * e) / scale);
    }
    if (!(err <= 1.0)) {
      // Non-finite errors shrink the step as far as the driver allows.
      const double fac = std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
      return {false, h * fac};
    }
    const double fac = err == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
    pending_ = history_.TakeBuffer();
    pending_.t0 = t;
    pending_.t1 = t_new;
    double* c = pending_.c.data();
    for (std::size_t k = 0; k < size_; ++k) {
      const double r2 = y_new_[k] - y_[k];
      const double r3 = h * k_[0][k] - r2;
      double d = 0.0;
      for (int j = 0; j < 7; ++j) d += kD[j] * k_[j][k];
      c[5 * k] = y_[k];
      c[5 * k + 1] = r2;
      c[5 * k + 2] = r3;
      c[5 * k + 3] = r2 - h * k_[6][k] - r3;
      c[5 * k + 4] = h * d;
    }
    dense_.Set(t, t_new, &pending_, &y_new_);
    return {true, h * fac};
  }

  const DenseStep& step() const override { return dense_; }

  void Advance() override {
    y_.swap(y_new_);
    k_[0].swap(k_[6]);
    history_.Push(std::move(pending_));
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kDopri5;
    stats.rhs_evaluations = evaluations_;
    stats.history_bytes = history_.peak_bytes();
    stats.history_steps = history_.peak_steps();
  }

 private:
  // The rows of the delay equation in the state's layout, from the one description.
  void Assemble() {
    const FamilyModel model(params_);
    const std::int64_t n = params_.n;
    const auto at = [&](std::int64_t x) { return (x / n) * m_ + x % n + 1; };
    std::vector<std::vector<Entry>> rows(size_);
    delays_ = {0.0};
    const std::vector<double> positive = EquationDelays(params_);
    delays_.insert(delays_.end(), positive.begin(), positive.end());
    const auto id = [&](double tau) {
      return static_cast<std::int32_t>(std::lower_bound(delays_.begin(), delays_.end(), tau) -
                                       delays_.begin());
    };
    model.VisitDelayed(
        [&](std::int64_t r, std::int64_t c, double v, double tau) {
          rows[static_cast<std::size_t>(at(r))].push_back({at(c), v, id(tau)});
        },
        [&](std::int64_t r, int which, double v, double tau) {
          rows[static_cast<std::size_t>(at(r))].push_back({-1 - which, v, id(tau)});
          leader_used_.resize(delays_.size(), false);
          leader_used_[static_cast<std::size_t>(id(tau))] = true;
        });
    leader_used_.resize(delays_.size(), false);
    // Split by kind (undelayed state, delayed state, leader), each in the visit's order.
    state_start_.assign(size_ + 1, 0);
    delayed_start_.assign(size_ + 1, 0);
    leader_start_.assign(size_ + 1, 0);
    for (std::size_t r = 0; r < size_; ++r) {
      for (const Entry& e : rows[r]) {
        if (e.col < 0) {
          leaders_.push_back(e);
        } else if (e.id == 0) {
          state_.push_back(e);
        } else {
          delayed_.push_back(e);
        }
      }
      state_start_[r + 1] = state_.size();
      delayed_start_[r + 1] = delayed_.size();
      leader_start_[r + 1] = leaders_.size();
    }
  }

  // The leader at s; `left`: its left limit (the stages of a step that ends on a breakpoint
  // see the segment they belong to: the leader step's velocity is 0 at s = 0-, a profile
  // point's acceleration that of the segment before).
  LeaderState LeaderAt(double s, bool left) const {
    return scenario_.Leader(left ? std::nextafter(s, -HUGE_VAL) : s);
  }

  // Where each delayed argument t - tau lies: before 0 (the equilibrium), at the initial state
  // (no step finished yet), or in a finished step.
  struct Lookup {
    DelayHistory::Point point;
  };

  // Before the first finished step every delayed lookup reads coefficients in the history's
  // layout too: the history before 0 is linear in s, c0 + s c1 (theta = s), and the initial
  // state constant (theta = 0).
  void BuildStart() {
    before_.assign(5 * size_, 0.0);
    initial_.assign(5 * size_, 0.0);
    for (std::size_t k = 0; k < size_; ++k) {
      const auto block = static_cast<std::int64_t>(k) / m_;
      const auto i = static_cast<std::size_t>(static_cast<std::int64_t>(k) % m_);
      if (block == 0) {
        before_[5 * k] = y0_[i];
        before_[5 * k + 1] = y0_[static_cast<std::size_t>(m_) + i];
      } else if (block == 1) {
        before_[5 * k] = y0_[k];
      }
      initial_[5 * k] = y0_[k];
    }
  }

  void Evaluate(const std::vector<double>& y, std::vector<double>& dydt, double t, bool left) {
    ++evaluations_;
    for (std::size_t d = 0; d < delays_.size(); ++d) {
      const double s = t - delays_[d];
      if (d == 0 || leader_used_[d]) leader_[d] = LeaderAt(s, left);
      if (d == 0) continue;
      Lookup& l = points_[d];
      if (s < 0.0 || (left && s == 0.0)) {
        l.point = {before_.data(), s};
      } else if (history_.empty()) {
        l.point = {initial_.data(), 0.0};
      } else {
        l.point = history_.Locate(s, left);
      }
    }
    const double* __restrict yy = y.data();
    for (std::size_t r = 0; r < size_; ++r) {
      double sum = 0.0;
      for (std::size_t k = state_start_[r]; k < state_start_[r + 1]; ++k) {
        sum += state_[k].value * yy[state_[k].col];
      }
      for (std::size_t k = delayed_start_[r]; k < delayed_start_[r + 1]; ++k) {
        const Entry& x = delayed_[k];
        const DelayHistory::Point& p = points_[static_cast<std::size_t>(x.id)].point;
        sum += x.value * Interpolate(p.c + 5 * x.col, p.theta);
      }
      for (std::size_t k = leader_start_[r]; k < leader_start_[r + 1]; ++k) {
        const Entry& x = leaders_[k];
        const LeaderState& l = leader_[static_cast<std::size_t>(x.id)];
        sum += x.value * (x.col == -1 ? l.z : x.col == -2 ? l.v : l.a);
      }
      dydt[r] = sum;
    }
    // The leader's entries follow the scenario (they are read from it, not from the state).
    dydt[0] = leader_[0].v;
    dydt[static_cast<std::size_t>(m_)] = leader_[0].a;
    const double segment = segment_ >= 0 ? segment_ : t;
    for (const Disturbance& d : scenario_.disturbances) {
      dydt[static_cast<std::size_t>(top_ + d.vehicle)] += d.Forcing(params_.order, t, segment);
    }
  }

  PlatoonParams params_;
  Scenario scenario_;
  SolverOptions options_;
  std::int64_t m_;
  std::size_t size_;
  std::int64_t top_ = 0;
  std::vector<double> y_, y0_, y_new_, stage_;
  std::vector<double> k_[7];
  std::vector<double> delays_;  // 0, then the distinct positive delays, increasing
  std::vector<std::size_t> state_start_, delayed_start_, leader_start_;
  std::vector<Entry> state_, delayed_, leaders_;
  std::vector<double> before_, initial_;  // BuildStart()
  std::vector<Lookup> points_;
  std::vector<LeaderState> leader_;
  std::vector<bool> leader_used_;  // by delay id: some entry reads the leader at t - tau
  DelayHistory history_;
  HistoryStep pending_;
  DelayDenseStep dense_;
  double segment_ = -1.0;
  double feed_jump_ = 0.0, feed_jump_time_ = 0.0;
  std::int64_t evaluations_ = 0;
};

}  // namespace

std::unique_ptr<Stepper> MakeDelayStepper(const PlatoonParams& params, const Scenario& scenario,
                                          const SolverOptions& options) {
  return std::make_unique<DelayStepper>(params, scenario, options);
}

}  // namespace platoon
