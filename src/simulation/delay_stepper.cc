// The delayed platoon's integrator (delay_integrator.h): Dormand-Prince 5(4) by the method of
// steps, the right-hand side assembled once from FamilyModel::VisitDelayed as sparse rows over
// one source vector: the state, then per distinct delay the components some row reads at
// t - tau, then the leader's quantities at each delay. An evaluation fills the source (one
// history lookup per distinct delay, a binary search over the steps kept, then one interpolation
// per component that delay reaches, in contiguous runs) and applies the rows, stored as the
// diagonals of each block of the state (delay_rows.h): O(nonzeros), in loops over contiguous
// memory.
//
// The active window: a vehicle whose state, history and right-hand side are those of the
// start, and whose sources are too, keeps them bitwise (its rows sum the same operands in the
// same order to the same 0). The run holds the support, the vehicles 0..support-1 that have
// moved (or that the leader, a disturbance or a history that is not at rest reaches), and
// integrates the first w = support + margin vehicles of every block, margin = spread (the
// farthest predecessor a row reads) times the evaluations of one step attempt, so that nothing
// past w can move within a step: every operation on the vehicles below w is the full run's, and
// the result is bitwise that of the full run. A platoon that starts in uniform motion (the
// profile) has a history that is not at rest: the window is then the whole platoon.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "delay_history.h"
#include "delay_rows.h"
#include "platoon/common/validation.h"
#include "platoon/model/family.h"
#include "platoon/simulation/delay_integrator.h"
#include "platoon/simulation/stepper.h"

namespace platoon {
namespace {

using delay_detail::DelayHistory;
using delay_detail::DelayRows;
using delay_detail::HistoryStep;
using delay_detail::SourceEntry;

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
constexpr double kE[7] = {71.0 / 57600,      0.0,        -71.0 / 16695, 71.0 / 1920,
                          -17253.0 / 339200, 22.0 / 525, -1.0 / 40};
constexpr double kD[7] = {-12715105075.0 / 11282082432.0,  0.0,
                          87487479700.0 / 32700410799.0,   -10690763975.0 / 1880347072.0,
                          701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0,
                          69997945.0 / 29380423.0};

// One entry of the delay equation in the state's layout (blocks of N+1): the value of column
// `col` (or, for col < 0, the leader's quantity -1 - col: z, z', z'') at t - delays[id].
struct Entry {
  std::int64_t col = 0;
  double value = 0.0;
  std::int32_t id = 0;  // 0: undelayed
};

// Overlapping steps: the sweeps stop once no stage derivative moves by more than kSweepTol of
// the error control's scale (h |k_s^(j) - k_s^(j-1)|_i <= kSweepTol (atol + rtol max(|y_i(t)|,
// |y_i(t + h)|)) for every stage s and component i); a step whose sweeps have not settled after
// kMaxSweeps is rejected and retried at half its length. The second sweep settles the stages
// without a third when the contraction (the third sweep's change over the second's, measured
// every kRemeasure overlapping steps and whenever the step grows kRemeasureGrowth past the
// step it was measured at) times its change, doubled for safety, is within kSweepTol: the
// third sweep would have moved the stages by about that much (on the leader step of
// bench_delays the contraction is about 1e-3, so most steps take two sweeps). The sweeps after
// the first recompute only the stages whose delayed argument passes the step's start.
constexpr double kSweepTol = 1e-2;
constexpr int kMaxSweeps = 4;
constexpr int kRemeasure = 16;
constexpr double kRemeasureGrowth = 0.1;

// max(init, f(lo), ..., f(hi - 1)) in four independent chains (one chain waits on every
// comparison); like std::max it passes over NaN values of f.
template <class F>
double MaxOver(std::size_t lo, std::size_t hi, double init, F&& f) {
  double m0 = init, m1 = init, m2 = init, m3 = init;
  std::size_t i = lo;
  for (; i + 4 <= hi; i += 4) {
    m0 = std::max(m0, f(i));
    m1 = std::max(m1, f(i + 1));
    m2 = std::max(m2, f(i + 2));
    m3 = std::max(m3, f(i + 3));
  }
  for (; i < hi; ++i) m0 = std::max(m0, f(i));
  return std::max(std::max(m0, m1), std::max(m2, m3));
}

// Where a delayed argument s past `from` (the current step's start) is read: the coefficients
// `c` at theta = (s - origin) / span (the current step's own extension, or the last finished
// step's, extrapolated, before the first sweep).
struct Inside {
  double from = HUGE_VAL;
  const double* c = nullptr;
  double origin = 0.0, span = 1.0;
};

class DelayDenseStep final : public DenseStep {
 public:
  DelayDenseStep(std::int64_t m, int blocks)
      : window_(ActiveWindow::Full(m, false)), blocks_(blocks) {}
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
    delay_detail::InterpolateRun(c, y1_->size(), theta, 0, count, y);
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
        overlap_(options.delay_overlap),
        m_(params.vehicles()),
        size_(static_cast<std::size_t>(params.state_size())),
        y_(scenario.InitialState(params)),
        dense_(m_, params.blocks()) {
    ValidateDelayHistory(params);
    w_ = static_cast<std::size_t>(m_);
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
    for (auto& p : previous_) p.assign(size_, 0.0);
    // Past the window these hold the start's values throughout.
    stage_ = y_;
    y_new_ = y_;
    blank_.assign(5 * size_, 0.0);
    std::copy(y_.begin(), y_.end(), blank_.begin());
    BuildStart();
    leader_.resize(delays_.size());
    top_ = (params.order - 1) * m_;
    StartWindow();
  }

  const std::vector<double>& state() const override { return y_; }
  // The capped method of steps: no step longer than tau_min.
  double max_step() const override {
    return !overlap_ && delays_.size() > 1 ? delays_[1] : HUGE_VAL;
  }

  void BeginSegment(double t) override {
    if (feed_jump_ != 0.0 && t == feed_jump_time_) {
      y_[static_cast<std::size_t>(3 * m_ + 1)] += feed_jump_;
    }
    segment_ = t;
    Evaluate(y_, k_[0], t, false, Inside{});
  }

  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) {
      y_[static_cast<std::size_t>(jump.index)] += jump.delta;
      support_ = std::max(support_, static_cast<std::size_t>(jump.index % m_) + 1);
    }
    w_ = std::min(static_cast<std::size_t>(m_), std::max(w_, support_ + margin_));
  }

  // Without overlap (h <= tau_min, or the capped method) one sweep of the stages: every delayed
  // argument t + c h - tau <= t lies in a finished step. With overlap the arguments past t read
  // the step's own continuous extension: the first sweep from the last finished step's,
  // extrapolated, every later one from the extension the previous sweep built, until the stages
  // settle (kSweepTol) or kMaxSweeps pass (the step is rejected, retried at h / 2).
  Trial TryStep(double t, double h, double t_new) override {
    if (pending_.c.empty()) pending_ = history_.TakeBuffer(blank_);
    const bool overlap = overlap_ && t_new - delays_[1] > t;
    Inside inside;
    if (overlap) {
      if (history_.empty()) {
        inside = {t, initial_.data(), t, 1.0};
      } else {
        const HistoryStep& last = history_.back();
        inside = {t, last.c.data(), last.t0, last.t1 - last.t0};
      }
    }
    // The stages before `first` read finished steps only: the later sweeps keep them.
    int first = 1;
    while (overlap && first < 6 && StageTime(first, t, h, t_new) - delays_[1] <= t) ++first;
    // The sweep after the last one would move the stages by about contraction_ times the last
    // change: with a contraction measured at this step size or above (a third sweep every
    // kRemeasure overlapping steps), the second sweep settles the stages once that is within
    // kSweepTol.
    const bool measure = overlap && (++since_measure_ >= kRemeasure || h > contraction_h_);
    double last_change = 0.0;
    for (int sweep = 1;; ++sweep) {
      if (sweep > 1) {
        for (int s = first; s < 7; ++s) k_[s].swap(previous_[s]);
      }
      Stages(t, h, t_new, inside, sweep == 1 ? 1 : first);
      if (!overlap) break;
      if (sweep > 1) {
        ++sweeps_;
        const double change = Change(h, first);
        if (sweep == 3 && measure && last_change > 0) {
          contraction_ = change / last_change;
          contraction_h_ = h * (1 + kRemeasureGrowth);
          since_measure_ = 0;
        }
        if (change <= kSweepTol) break;
        if (sweep == 2 && !measure && 2 * contraction_ * change <= kSweepTol) break;
        last_change = change;
        if (sweep == kMaxSweeps) {
          ++unsettled_;
          return {false, 0.5 * h};
        }
      }
      DelayedExtension(h);
      inside = {t, pending_.c.data(), t, h};
    }
    const double err = ErrorAndExtension(h);
    if (!(err <= 1.0)) {
      // Non-finite errors shrink the step as far as the driver allows.
      const double fac = std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
      return {false, h * fac};
    }
    const double fac = err == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
    pending_.t0 = t;
    pending_.t1 = t_new;
    dense_.Set(t, t_new, &pending_, &y_new_);
    return {true, h * fac};
  }

  const DenseStep& step() const override { return dense_; }

  void Advance() override {
    y_.swap(y_new_);
    k_[0].swap(k_[6]);
    history_.Push(std::move(pending_));
    window_rows_ += static_cast<std::int64_t>(w_);
    GrowWindow();
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kDopri5;
    stats.rhs_evaluations = evaluations_;
    stats.history_bytes = history_.peak_bytes();
    stats.history_steps = history_.peak_steps();
    stats.window_vehicles = static_cast<std::int64_t>(w_);
    stats.window_rows = window_rows_;
  }

 private:
  // The time of stage s (the last two at the step's end, t_new exactly).
  static double StageTime(int s, double t, double h, double t_new) {
    return s >= 5 ? t_new : t + kC[s] * h;
  }

  // The six stages of Dormand-Prince from y_ and k_[0]: k_[1..6] and y_new_.
  void Stages(double t, double h, double t_new, const Inside& inside, int first) {
    for (int s = first; s < 7; ++s) {
      switch (s) {
        case 1:
          Combine<1>(h);
          break;
        case 2:
          Combine<2>(h);
          break;
        case 3:
          Combine<3>(h);
          break;
        case 4:
          Combine<4>(h);
          break;
        case 5:
          Combine<5>(h);
          break;
        default:
          Combine<6>(h);
          break;
      }
      const double ts = StageTime(s, t, h, t_new);
      if (s == 6) {
        y_new_.swap(stage_);
        Evaluate(y_new_, k_[6], ts, true, inside);
      } else {
        Evaluate(stage_, k_[s], ts, true, inside);
      }
    }
  }

  // stage_ = y_ + h sum_{j < S} a_Sj k_j, one pass that the compiler vectorizes.
  template <int S>
  void Combine(double h) {
    const double* __restrict k[S];
    for (int j = 0; j < S; ++j) k[j] = k_[j].data();
    const double* __restrict y = y_.data();
    double* __restrict out = stage_.data();
    for (std::size_t lo = 0; lo < size_; lo += static_cast<std::size_t>(m_)) {
      for (std::size_t i = lo; i < lo + w_; ++i) {
        double sum = 0.0;
        // The zeros of the tableau are skipped, so their stages are not read.
        for (int j = 0; j < S; ++j) {
          if (kA[S][j] != 0.0) sum += kA[S][j] * k[j][i];
        }
        out[i] = y[i] + h * sum;
      }
    }
  }

  // The sweep's change: max over stages and components of h |k_s - previous_s| / scale.
  double Change(double h, int first) const {
    double worst = 0.0;
    for (std::size_t lo = 0; lo < size_; lo += static_cast<std::size_t>(m_)) {
      worst = MaxOver(lo, lo + w_, worst, [&](std::size_t k) {
        double d = 0.0;
        for (int s = first; s < 7; ++s) d = std::max(d, std::abs(k_[s][k] - previous_[s][k]));
        const double scale =
            options_.atol + options_.rtol * std::max(std::abs(y_[k]), std::abs(y_new_[k]));
        return h * d / scale;
      });
    }
    return worst;
  }

  // Dormand-Prince's continuous extension of one component over the step [t, t + h]: y(t),
  // y(t + h) - y(t), h k_1 - (y(t + h) - y(t)), that minus h k_7 and the previous term, and
  // h sum_j d_j k_j (`d`), the coefficients the dense output evaluates.
  struct Extension {
    double c0, c1, c2, c3, c4;
  };
  static Extension ExtensionOf(double h, double y, double y1, double k0, double k6, double d) {
    const double r2 = y1 - y;
    const double r3 = h * k0 - r2;
    return {y, r2, r3, r2 - h * k6 - r3, h * d};
  }

  // The error estimate max_i |h sum_j e_j k_j,i| / (atol + rtol max(|y_i(t)|, |y_i(t + h)|)) and,
  // in the same pass over the stages, the step's complete continuous extension.
  double ErrorAndExtension(double h) {
    const double* __restrict k[7];
    for (int j = 0; j < 7; ++j) k[j] = k_[j].data();
    const double* __restrict y = y_.data();
    const double* __restrict y1 = y_new_.data();
    const std::size_t n = size_;
    double* __restrict c0 = pending_.c.data();
    double* __restrict c1 = c0 + n;
    double* __restrict c2 = c0 + 2 * n;
    double* __restrict c3 = c0 + 3 * n;
    double* __restrict c4 = c0 + 4 * n;
    double err = 0.0;
    for (std::size_t lo = 0; lo < n; lo += static_cast<std::size_t>(m_)) {
      err = MaxOver(lo, lo + w_, err, [&](std::size_t i) {
        double e = 0.0, d = 0.0;
        for (int j = 0; j < 7; ++j) {
          if (kE[j] != 0.0) e += kE[j] * k[j][i];
          if (kD[j] != 0.0) d += kD[j] * k[j][i];
        }
        const Extension x = ExtensionOf(h, y[i], y1[i], k[0][i], k[6][i], d);
        c0[i] = x.c0;
        c1[i] = x.c1;
        c2[i] = x.c2;
        c3[i] = x.c3;
        c4[i] = x.c4;
        const double scale =
            options_.atol + options_.rtol * std::max(std::abs(y[i]), std::abs(y1[i]));
        return std::abs(h * e) / scale;
      });
    }
    return err;
  }

  // The continuous extension of the blocks some delay reads, for the next sweep (the accepted
  // step's is complete, ErrorAndExtension, for the observers and the history).
  void DelayedExtension(double h) {
    const double* __restrict k[7];
    for (int j = 0; j < 7; ++j) k[j] = k_[j].data();
    const double* __restrict y = y_.data();
    const double* __restrict y1 = y_new_.data();
    const std::size_t n = size_;
    // Five pointers, so that the compiler sees the streams apart and vectorizes.
    double* __restrict c0 = pending_.c.data();
    double* __restrict c1 = c0 + n;
    double* __restrict c2 = c0 + 2 * n;
    double* __restrict c3 = c0 + 3 * n;
    double* __restrict c4 = c0 + 4 * n;
    for (std::size_t lo = 0; lo < n; lo += static_cast<std::size_t>(m_)) {
      if (!delayed_block_[lo / static_cast<std::size_t>(m_)]) continue;
      for (std::size_t i = lo; i < lo + w_; ++i) {
        double d = 0.0;
        for (int j = 0; j < 7; ++j) {
          if (kD[j] != 0.0) d += kD[j] * k[j][i];
        }
        const Extension x = ExtensionOf(h, y[i], y1[i], k[0][i], k[6][i], d);
        c0[i] = x.c0;
        c1[i] = x.c1;
        c2[i] = x.c2;
        c3[i] = x.c3;
        c4[i] = x.c4;
      }
    }
  }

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
          const std::int64_t row = at(r) % m_, col = at(c) % m_;
          spread_ = std::max<std::int64_t>(spread_, row - col);
          ahead_ = std::max<std::int64_t>(ahead_, col - row);
        },
        [&](std::int64_t r, int which, double v, double tau) {
          rows[static_cast<std::size_t>(at(r))].push_back({-1 - which, v, id(tau)});
          leader_reach_ = std::max<std::int64_t>(leader_reach_, at(r) % m_ + 1);
          leader_used_.resize(delays_.size(), false);
          leader_used_[static_cast<std::size_t>(id(tau))] = true;
        });
    leader_used_.resize(delays_.size(), false);
    // The source: the state, then per positive delay d a block of size_ at d size_ (the
    // components read at t - tau_d), then the leader's z, z', z'' at t - tau_d at
    // leader_base_ + 3 d. Each row keeps the visit's order within its kind (undelayed state,
    // delayed state, leader).
    const auto blocks = static_cast<std::int64_t>(delays_.size());
    leader_base_ = blocks * static_cast<std::int64_t>(size_);
    source_.assign(static_cast<std::size_t>(leader_base_ + 3 * blocks), 0.0);
    std::vector<std::vector<bool>> needed(delays_.size(), std::vector<bool>(size_, false));
    row_start_.assign(size_ + 1, 0);
    for (std::size_t r = 0; r < size_; ++r) {
      for (int kind = 0; kind < 3; ++kind) {
        for (const Entry& e : rows[r]) {
          const int of = e.col < 0 ? 2 : e.id == 0 ? 0 : 1;
          if (of != kind) continue;
          const std::int64_t index = e.col < 0 ? leader_base_ + 3 * e.id + (-1 - e.col)
                                               : e.id * static_cast<std::int64_t>(size_) + e.col;
          if (kind == 1)
            needed[static_cast<std::size_t>(e.id)][static_cast<std::size_t>(e.col)] = true;
          entries_.push_back({index, e.value});
        }
      }
      row_start_[r + 1] = entries_.size();
    }
    // The components each delay reaches, as runs of consecutive indices.
    needed_.assign(delays_.size(), {});
    delayed_block_.assign(static_cast<std::size_t>(params_.blocks()), false);
    for (std::size_t d = 1; d < delays_.size(); ++d) {
      for (std::size_t k = 0; k < size_; ++k) {
        if (!needed[d][k]) continue;
        const auto i = static_cast<std::int64_t>(k);
        if (!needed_[d].empty() && needed_[d].back().second == i && i % m_ != 0) {
          ++needed_[d].back().second;
        } else {
          needed_[d].push_back({i, i + 1});
        }
        delayed_block_[k / static_cast<std::size_t>(m_)] = true;
      }
    }
    rows_.Build(row_start_, entries_, static_cast<std::size_t>(m_), leader_base_,
                static_cast<std::int64_t>(size_));
  }

  // The leader at s; `left`: its left limit (the stages of a step that ends on a breakpoint
  // see the segment they belong to: the leader step's velocity is 0 at s = 0-, a profile
  // point's acceleration that of the segment before).
  LeaderState LeaderAt(double s, bool left) const {
    return scenario_.Leader(left ? std::nextafter(s, -HUGE_VAL) : s);
  }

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
        before_[k] = y0_[i];
        before_[size_ + k] = y0_[static_cast<std::size_t>(m_) + i];
      } else if (block == 1) {
        before_[k] = y0_[k];
      }
      initial_[k] = y0_[k];
    }
  }

  // The support at the start: the vehicles that read the leader, the disturbed ones, and every
  // vehicle below the last one that is not at rest (a right-hand side that is not 0 at the
  // start, or a history before 0 that is not its state at 0). The window then keeps the margin.
  void StartWindow() {
    const auto m = static_cast<std::size_t>(m_);
    if (!options_.active_window) return;  // w_ = m: every vehicle throughout
    margin_ = static_cast<std::size_t>(spread_) * static_cast<std::size_t>(6 * kMaxSweeps + 2);
    std::vector<double> rate(size_, 0.0);
    Evaluate(y_, rate, 0.0, false, Inside{});
    --evaluations_;
    support_ = static_cast<std::size_t>(leader_reach_);
    for (const Disturbance& d : scenario_.disturbances) {
      support_ = std::max(support_, static_cast<std::size_t>(d.vehicle) + 1);
    }
    for (std::size_t i = m; i-- > support_;) {
      if (!AtRest(i, rate)) {
        support_ = i + 1;
        break;
      }
    }
    w_ = std::min(m, support_ + margin_);
  }

  bool AtRest(std::size_t i, const std::vector<double>& rate) const {
    for (std::size_t k = i; k < size_; k += static_cast<std::size_t>(m_)) {
      if (rate[k] != 0.0 || before_[k] != y_[k] || before_[size_ + k] != 0.0) return false;
    }
    return true;
  }

  // After a step: the last vehicle below w_ whose state, rate or last history step is not the
  // start's extends the support.
  void GrowWindow() {
    const auto m = static_cast<std::size_t>(m_);
    if (w_ == m) return;
    const std::vector<double>& c = history_.back().c;
    for (std::size_t i = w_; i-- > support_;) {
      bool moved = false;
      for (std::size_t k = i; k < size_ && !moved; k += m) {
        moved = y_[k] != blank_[k] || k_[0][k] != 0.0 || c[size_ + k] != 0.0 ||
                c[2 * size_ + k] != 0.0 || c[3 * size_ + k] != 0.0 || c[4 * size_ + k] != 0.0;
      }
      if (moved) {
        support_ = i + 1;
        break;
      }
    }
    w_ = std::min(m, support_ + margin_);
  }

  void Evaluate(const std::vector<double>& y, std::vector<double>& dydt, double t, bool left,
                const Inside& inside) {
    ++evaluations_;
    double* __restrict src = source_.data();
    // The rows below w_ read the sources below w_ + ahead_.
    const auto m = static_cast<std::size_t>(m_);
    const std::size_t reach = std::min(m, w_ + static_cast<std::size_t>(ahead_));
    // The rows read the state from y itself unless a diagonal spans the state's end.
    for (std::size_t lo = 0; lo < size_ && !rows_.split(); lo += m) {
      std::copy(y.begin() + static_cast<std::ptrdiff_t>(lo),
                y.begin() + static_cast<std::ptrdiff_t>(lo + reach), src + lo);
    }
    for (std::size_t d = 0; d < delays_.size(); ++d) {
      const double s = t - delays_[d];
      if (d == 0 || leader_used_[d]) {
        const LeaderState l = LeaderAt(s, left);
        leader_[d] = l;
        double* to = src + leader_base_ + 3 * static_cast<std::int64_t>(d);
        to[0] = l.z;
        to[1] = l.v;
        to[2] = l.a;
      }
      if (d == 0) continue;
      DelayHistory::Point p;
      if (s < 0.0 || (left && s == 0.0)) {
        p = {before_.data(), s};
      } else if (s > inside.from) {
        p = {inside.c, (s - inside.origin) / inside.span};
      } else if (history_.empty()) {
        p = {initial_.data(), 0.0};
      } else {
        p = history_.Locate(s, left);
      }
      double* __restrict to = src + static_cast<std::int64_t>(d) * static_cast<std::int64_t>(size_);
      const double* __restrict c = p.c;
      const double theta = p.theta;
      for (const auto& [begin, end] : needed_[d]) {
        const auto b = static_cast<std::size_t>(begin);
        const std::size_t e = std::min(static_cast<std::size_t>(end), b - b % m + reach);
        if (b < e) delay_detail::InterpolateRun(c, size_, theta, b, e, to);
      }
    }
    rows_.Apply(rows_.split() ? y.data() : src, src, dydt.data(), w_);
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
  bool overlap_ = true;  // SolverOptions::delay_overlap
  std::int64_t m_;
  std::size_t size_;
  std::int64_t top_ = 0;
  std::vector<double> y_, y0_, y_new_, stage_;
  std::vector<double> k_[7];
  std::vector<double> delays_;  // 0, then the distinct positive delays, increasing
  std::vector<std::size_t> row_start_;
  std::vector<SourceEntry> entries_;
  std::vector<double> source_;  // Assemble(): the values the rows read
  std::int64_t leader_base_ = 0;
  // By delay id: the components read, as half-open runs [first, end).
  std::vector<std::vector<std::pair<std::int64_t, std::int64_t>>> needed_;
  std::vector<bool> delayed_block_;  // by block of the state: some delay reads a component
  DelayRows rows_;                   // the rows of entries_ as diagonals
  std::vector<double> previous_[7];  // the previous sweep's stage derivatives
  std::int64_t sweeps_ = 0, unsettled_ = 0;
  // The sweeps' contraction: the third sweep's change over the second's, measured at steps up
  // to contraction_h_ (1 and 0: not yet measured), kRemeasure overlapping steps ago at most.
  double contraction_ = 1.0, contraction_h_ = 0.0;
  int since_measure_ = 0;
  std::vector<double> before_, initial_;  // BuildStart()
  std::vector<LeaderState> leader_;
  std::vector<bool> leader_used_;  // by delay id: some entry reads the leader at t - tau
  DelayHistory history_;
  HistoryStep pending_;
  DelayDenseStep dense_;
  double segment_ = -1.0;
  double feed_jump_ = 0.0, feed_jump_time_ = 0.0;
  std::int64_t evaluations_ = 0;
  // The active window (see the top): rows read sources up to spread_ vehicles before them and
  // ahead_ after; the rows below leader_reach_ read the leader.
  std::int64_t spread_ = 0, ahead_ = 0, leader_reach_ = 1;
  std::size_t support_ = 0, margin_ = 0, w_ = 0;
  std::int64_t window_rows_ = 0;  // sum over accepted steps of w_
  std::vector<double> blank_;     // the history coefficients of a vehicle at rest at the start
};

}  // namespace

std::unique_ptr<Stepper> MakeDelayStepper(const PlatoonParams& params, const Scenario& scenario,
                                          const SolverOptions& options) {
  return std::make_unique<DelayStepper>(params, scenario, options);
}

}  // namespace platoon
