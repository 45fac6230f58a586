// The rational method on the model family's other members (family_rational_stepper.h): the
// method of rational_integrator.h on y' = A y + B C(t) in the user's frame.
//
// One solve (I - s A~) (y, C) = (r, C_r) of the augmented system: the leader's chain first,
// C_a = C_ra, C_v = C_rv + s C_a, C_z = C_rz + s C_v; then every follower's chain
// z = r_z + s v, v = r_v + s a (and with feedforward a = (r_a + s q U) / (1 + s p)) leaves one
// unknown w per vehicle (order 2: v; order 3: a; feedforward: U), each state an affine function
// z_j = b_z,j + k_z,j w_j (likewise v, a), and the top row
//   D_i w_i - g_i sum_terms (c_z z_j + c_v v_j + c_a a_j) - [ff, i >= 2] g_i w_{i-1}
//     = r_top,i + [ff, i = 1] g_i C_a
// with (D, g) = (1, s) (order 2), (1 + s p_i, s q_i) (order 3), (1 + s / h, s / h)
// (feedforward): a banded system in w with r sub-diagonals and one super-diagonal. On a
// one-way path it is lower triangular, and OneWaySweep (family_one_way_sweep.h) solves it in
// one forward pass; the pivoted banded solve here serves every other row and is the sweep's
// reference.
//
// A step forms the seven powers W^j y (W = (I - s A~)^{-1}), then the new state
// sum_j c_j W^j y and the error estimate in one pass over them.

#include "family_rational_stepper.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "family_one_way_sweep.h"
#include "platoon/model/family.h"
#include "platoon/simulation/active_window.h"
#include "platoon/simulation/dense_output.h"
#include "platoon/simulation/rational_integrator.h"
#include "rational_constants.h"

namespace platoon::rational_detail {
namespace {

// Gaussian elimination with partial pivoting on a band matrix (kl sub-, ku super-diagonals,
// the pivoting's fill in kl more), factored once and solved many times.
class BandLu {
 public:
  void Reset(std::int64_t n, int kl, int ku) {
    n_ = n;
    kl_ = kl;
    ku_ = ku;
    width_ = 2 * kl + ku + 1;
    band_.assign(static_cast<std::size_t>(n * width_), 0.0);
    lower_.assign(static_cast<std::size_t>(n * kl), 0.0);
    pivot_.assign(static_cast<std::size_t>(n), 0);
    inverse_.assign(static_cast<std::size_t>(n), 0.0);
  }
  void Clear() { std::fill(band_.begin(), band_.end(), 0.0); }
  std::int64_t size() const { return n_; }
  double& at(std::int64_t i, std::int64_t j) {
    return band_[static_cast<std::size_t>(i * width_ + (j - i + kl_))];
  }
  double at(std::int64_t i, std::int64_t j) const {
    return band_[static_cast<std::size_t>(i * width_ + (j - i + kl_))];
  }

  // False on a zero or non-finite pivot.
  bool Factor() {
    for (std::int64_t k = 0; k < n_; ++k) {
      const std::int64_t last_row = std::min<std::int64_t>(n_ - 1, k + kl_);
      const std::int64_t last_col = std::min<std::int64_t>(n_ - 1, k + kl_ + ku_);
      std::int64_t p = k;
      for (std::int64_t i = k + 1; i <= last_row; ++i) {
        if (std::abs(at(i, k)) > std::abs(at(p, k))) p = i;
      }
      if (p != k) {
        for (std::int64_t j = k; j <= last_col; ++j) std::swap(at(k, j), at(p, j));
      }
      pivot_[static_cast<std::size_t>(k)] = p;
      const double pivot = at(k, k);
      if (!(std::abs(pivot) > 0.0) || !std::isfinite(pivot)) return false;
      inverse_[static_cast<std::size_t>(k)] = 1.0 / pivot;
      for (std::int64_t i = k + 1; i <= last_row; ++i) {
        const double l = at(i, k) / pivot;
        lower_[static_cast<std::size_t>(k * kl_ + (i - k - 1))] = l;
        at(i, k) = 0.0;
        if (l == 0.0) continue;
        for (std::int64_t j = k + 1; j <= last_col; ++j) at(i, j) -= l * at(k, j);
      }
    }
    return true;
  }

  void Solve(double* b) const {
    for (std::int64_t k = 0; k < n_; ++k) {
      const std::int64_t p = pivot_[static_cast<std::size_t>(k)];
      if (p != k) std::swap(b[k], b[p]);
      const std::int64_t last_row = std::min<std::int64_t>(n_ - 1, k + kl_);
      const double bk = b[k];
      for (std::int64_t i = k + 1; i <= last_row; ++i) {
        b[i] -= lower_[static_cast<std::size_t>(k * kl_ + (i - k - 1))] * bk;
      }
    }
    for (std::int64_t k = n_ - 1; k >= 0; --k) {
      const std::int64_t last_col = std::min<std::int64_t>(n_ - 1, k + kl_ + ku_);
      double sum = b[k];
      for (std::int64_t j = k + 1; j <= last_col; ++j) sum -= at(k, j) * b[j];
      b[k] = sum * inverse_[static_cast<std::size_t>(k)];
    }
  }

 private:
  std::int64_t n_ = 0;
  int kl_ = 0, ku_ = 0, width_ = 1;
  std::vector<double> band_, lower_, inverse_;
  std::vector<std::int64_t> pivot_;
};

// Quintic Hermite basis on theta in [0, 1] (as in rational_dense_output.cc).
std::array<double, 6> HermiteBasis(double th) {
  const double t2 = th * th, t3 = t2 * th, t4 = t3 * th, t5 = t4 * th;
  return {1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5, th - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
          0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),  10.0 * t3 - 15.0 * t4 + 6.0 * t5,
          -4.0 * t3 + 7.0 * t4 - 3.0 * t5,        0.5 * (t3 - 2.0 * t4 + t5)};
}

constexpr int kTerms = 6;  // FamilyRow::terms

// next = sum_{j=1..6} c_j P_j and, in P_7's place, est_0 y + sum_{j=1..7} est_j P_j, over
// `count` entries (P_j = p[j-1]; a loop the compiler vectorizes).
void CombinePowers(const std::array<double, kPoles>& weights,
                   const std::array<double, kPoles + 2>& estimate_weights,
                   const double* __restrict y, const std::array<double*, kPoles + 1>& p,
                   double* __restrict next, std::int64_t count) {
  const std::array<double, kPoles> c = weights;
  const std::array<double, kPoles + 2> e = estimate_weights;
  const std::array<double*, kPoles + 1> q = p;
  for (std::int64_t k = 0; k < count; ++k) {
    double x = 0.0, err = e[0] * y[k];
    for (std::size_t j = 0; j < kPoles; ++j) {
      x += c[j] * q[j][k];
      err += e[j + 1] * q[j][k];
    }
    next[k] = x;
    q[kPoles][k] = err + e[kPoles + 1] * q[kPoles][k];
  }
}

// The window (SolverOptions::active_window): on a one-way path (every row reads only the
// vehicles ahead and the leader) at rest beyond its initial support (a leader step or an
// initial displacement), the steps integrate vehicles 1..hi alone; the rest stay exactly at
// rest. The window's rows never read beyond it, so its values are the full run's; what the cut
// drops is the motion beyond it, which the last two vehicles drive: each solve's values there
// are kept below kWindowTruncation of atol / sum |c_j| (or the window grows and the step is
// repeated), and after each step the window keeps kWindowMargin (doubled on every repeat)
// beyond the last vehicle above that level.
constexpr double kWindowTruncation = 1e-3;
constexpr std::int64_t kWindowMargin = 32;

class FamilyRationalStepper final : public Stepper {
 public:
  FamilyRationalStepper(const PlatoonParams& params, const Scenario& scenario,
                        const SolverOptions& options, FamilySolve solve)
      : params_(params),
        scenario_(scenario),
        options_(options),
        method_(RationalMethod::Get()),
        model_(params),
        n_(params.n),
        m_(params.vehicles()),
        order_(params.order),
        blocks_(params.blocks()),
        ff_(params.feedforward),
        window_(ActiveWindow::Full(m_, false)),
        y_(scenario.InitialState(params)),
        f_(y_.size()),
        y_new_(y_.size()),
        f_new_(y_.size()),
        next_(y_.size()),
        zeros_(static_cast<std::size_t>(m_), 0.0),
        dense_(*this) {
    for (std::vector<double>& power : powers_) power.assign(y_.size(), 0.0);
    // The window (see kWindowMargin): one-way rows, a platoon at rest beyond the initial
    // support, a leader step or an initial displacement.
    const bool one_way = OneWayRows(model_);
    if (one_way && solve == FamilySolve::kFastest) {
      sweep_ = std::make_unique<OneWaySweep>(model_);
    } else {
      StoreRows();
    }
    hi_ = n_;
    if (options.active_window && one_way && scenario.kind != ScenarioKind::kProfile &&
        scenario.kind != ScenarioKind::kPositions) {
      std::int64_t support = 0;
      for (int b = 0; b < blocks_; ++b) {
        for (std::int64_t i = 1; i <= n_; ++i) {
          if (y_[static_cast<std::size_t>(b * m_ + i)] != 0.0) support = std::max(support, i);
        }
      }
      hi_ = std::min(n_, std::max<std::int64_t>(support, 1) + margin_);
    }
    window_ = WindowOf(hi_);
    double sum_c = 0.0;
    for (const double c : method_.c) sum_c += std::abs(c);
    level_ = kWindowTruncation * options.atol / sum_c;
  }

  const std::vector<double>& state() const override { return y_; }

  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) {
      Grow(jump.index % m_ + margin_);  // the jumping vehicle joins the window
      y_[static_cast<std::size_t>(jump.index)] += jump.delta;
    }
  }

  void BeginSegment(double t) override {
    t_ = t;
    a0_ = scenario_.Leader(t).a;
    const Drive c = ClockAt(t);
    SetLeader(y_, c);
    Derivative(y_, f_, c);
  }

  Trial TryStep(double t, double h, double t_new) override {
    const double s = method_.gamma * h;
    if (h != factored_h_) {
      factored_ok_ = Factor(s);
      factored_h_ = h;
    }
    if (!factored_ok_) {
      rejected_last_ = true;
      return {false, 0.5 * h};
    }
    Drive clock = ClockAt(t);
    const double* prev = y_.data();
    double edge = 0.0;
    for (std::vector<double>& power : powers_) {
      clock = Solve(prev, power.data(), clock, s);
      edge = std::max(edge, Edge(power.data()));
      prev = power.data();
    }
    solves_ += kPoles + 1;
    if (hi_ < n_ && edge > level_) {
      // The motion reaches the window's edge within the step: a wider window, the step again.
      margin_ = std::min<std::int64_t>(2 * margin_, n_);
      Grow(hi_ + margin_);
      return TryStep(t, h, t_new);
    }
    const double err = Combine();
    if (!(err <= 1.0)) {
      rejected_last_ = true;
      return {false,
              h * (std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 7.0)) : 0.2)};
    }
    y_new_.swap(next_);
    const Drive c_new = ClockAt(t_new);
    SetLeader(y_new_, c_new);
    Derivative(y_new_, f_new_, c_new);
    dense_.Set(t, t_new, ClockAt(t), c_new);
    double factor = err > 0 ? 0.9 * std::pow(err, -1.0 / 7.0) : 5.0;
    factor = std::clamp(factor, 0.2, rejected_last_ ? 1.0 : 5.0);
    if (factor >= 1.0 && factor <= 1.2) factor = 1.0;
    rejected_last_ = false;
    t_new_ = t_new;
    return {true, h * factor};
  }

  const DenseStep& step() const override { return dense_; }

  // next = sum_j c_j W^j y on the window and the error norm of the estimate
  // sum_j est_j W^j y (j = 0..7) against atol + rtol max(|y|, |next|) (+inf when the estimate
  // is not finite); the estimate overwrites W^7 y.
  double Combine() {
    double err = 0.0;
    bool finite = true;
    for (int b = 0; b < blocks_; ++b) {
      const std::int64_t first = b * m_ + 1, count = hi_;
      std::array<double*, kPoles + 1> p{};
      for (std::size_t j = 0; j < p.size(); ++j) p[j] = powers_[j].data() + first;
      CombinePowers(method_.c, est_, y_.data() + first, p, next_.data() + first, count);
      const double* __restrict y = y_.data() + first;
      const double* __restrict next = next_.data() + first;
      const double* __restrict estimate = p[kPoles];
      for (std::int64_t k = 0; k < count; ++k) {
        const double scale =
            options_.atol + options_.rtol * std::max(std::abs(y[k]), std::abs(next[k]));
        const double ek = std::abs(estimate[k]) / scale;
        err = ek > err ? ek : err;
        finite &= ek <= HUGE_VAL;
      }
    }
    return finite ? err : HUGE_VAL;
  }

  void Advance() override {
    y_.swap(y_new_);
    f_.swap(f_new_);
    t_ = t_new_;
    if (hi_ == n_) return;
    // Keep the margin beyond the last vehicle whose state exceeds the truncation level, and
    // grow by a second margin at once, so that the factors are rebuilt only every few steps.
    std::int64_t reached = 0;
    for (int b = 0; b < blocks_; ++b) {
      for (std::int64_t i = hi_; i > reached; --i) {
        if (std::abs(y_[static_cast<std::size_t>(b * m_ + i)]) > level_) {
          reached = i;
          break;
        }
      }
    }
    if (reached + margin_ > hi_) Grow(reached + 2 * margin_);
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kRational;
    stats.rhs_evaluations = evaluations_;
    stats.linear_solves = solves_;
  }

 private:
  class Dense final : public DenseStep {
   public:
    explicit Dense(const FamilyRationalStepper& s) : s_(s) {}
    void Set(double t0, double t1, Drive c0, Drive c1) {
      t0_ = t0;
      t1_ = t1;
      c0_ = c0;
      c1_ = c1;
      second_ = false;
    }
    double t0() const override { return t0_; }
    double t1() const override { return t1_; }
    const ActiveWindow& window() const override { return s_.window_; }
    FarField far_field() const override { return FarField{}; }
    int blocks() const override { return s_.blocks_; }
    const std::vector<double>& end_state() const override { return s_.y_new_; }
    const double* window_end_state() const override { return s_.y_new_.data(); }

    void WindowPositionsAt(double t, double* z) const override {
      const std::int64_t m = s_.m_;
      Interpolate(t, s_.y_.data(), s_.f_.data(), s_.f_.data() + m, s_.y_new_.data(),
                  s_.f_new_.data(), s_.f_new_.data() + m, z);
      z[0] = s_.scenario_.Leader(t).z;
    }

    void WindowStateAt(double t, double* y) const override {
      if (!second_) {
        // y'' = A y' + B C', C' = (z_0', z_0'', 0) on a segment (the buffers formed at first
        // use, zero beyond the window as every buffer).
        s_.g0_.resize(s_.y_.size());
        s_.g1_.resize(s_.y_.size());
        s_.Apply(s_.f_.data(), s_.g0_.data(), {c0_.v, c0_.a, 0.0});
        s_.Apply(s_.f_new_.data(), s_.g1_.data(), {c1_.v, c1_.a, 0.0});
        second_ = true;
      }
      const std::int64_t m = s_.m_;
      for (int b = 0; b < s_.blocks_; ++b) {
        const std::int64_t o = b * m;
        Interpolate(t, s_.y_.data() + o, s_.f_.data() + o, s_.g0_.data() + o, s_.y_new_.data() + o,
                    s_.f_new_.data() + o, s_.g1_.data() + o, y + o);
      }
      const LeaderState leader = s_.scenario_.Leader(t);
      y[0] = leader.z;
      y[m] = leader.v;
      if (s_.order_ == 3) y[2 * m] = c0_.a;
      if (s_.ff_) y[3 * m] = 0.0;
    }

   private:
    void Interpolate(double t, const double* p0, const double* d0, const double* dd0,
                     const double* p1, const double* d1, const double* dd1, double* out) const {
      const double h = t1_ - t0_;
      const double th = std::clamp((t - t0_) / h, 0.0, 1.0);
      const std::array<double, 6> w = HermiteBasis(th);
      const double w0 = w[0], w1 = w[1] * h, w2 = w[2] * h * h;
      const double w3 = w[3], w4 = w[4] * h, w5 = w[5] * h * h;
      for (std::int64_t i = 1; i <= s_.hi_; ++i) {
        out[i] = w0 * p0[i] + w1 * d0[i] + w2 * dd0[i] + w3 * p1[i] + w4 * d1[i] + w5 * dd1[i];
      }
    }

    const FamilyRationalStepper& s_;
    double t0_ = 0.0, t1_ = 0.0;
    Drive c0_, c1_;
    mutable bool second_ = false;
  };

  // The rows' terms for the banded solve and its right-hand side.
  void StoreRows() {
    const auto size = static_cast<std::size_t>(m_);
    w_.assign(static_cast<std::size_t>(n_), 0.0);
    for (std::vector<double>* v : {&p_, &g_, &kz_, &kv_, &ka_, &inv_}) v->assign(size, 0.0);
    q_.assign(size, 1.0);
    count_.assign(size, 0);
    const auto terms = static_cast<std::size_t>(m_ * kTerms);
    j_.assign(terms, 0);
    for (std::vector<double>* v : {&cz_, &cv_, &ca_, &gz_, &gv_, &ga_}) v->assign(terms, 0.0);
    for (std::int64_t i = 1; i <= n_; ++i) {
      const FamilyRow r = model_.Row(i);
      const auto ui = static_cast<std::size_t>(i);
      p_[ui] = r.p;
      q_[ui] = r.q;
      count_[ui] = r.count;
      for (int t = 0; t < r.count; ++t) {
        const StencilTerm& term = r.terms[static_cast<std::size_t>(t)];
        const std::size_t k = ui * kTerms + static_cast<std::size_t>(t);
        j_[k] = term.j;
        cz_[k] = term.z;
        cv_[k] = term.v;
        ca_[k] = order_ == 3 ? term.a : 0.0;
      }
    }
  }

  // The largest |value| of the window's last two vehicles in every block of x.
  double Edge(const double* x) const {
    if (hi_ == n_) return 0.0;
    double worst = 0.0;
    for (int b = 0; b < blocks_; ++b) {
      for (std::int64_t i = std::max<std::int64_t>(1, hi_ - 1); i <= hi_; ++i) {
        worst = std::max(worst, std::abs(x[b * m_ + i]));
      }
    }
    return worst;
  }

  // The window holds vehicles 1..last from now on (the new ones at rest: zero in every
  // buffer, which beyond the window is never written).
  void Grow(std::int64_t last) {
    last = std::min(last, n_);
    if (last <= hi_) return;
    hi_ = last;
    window_ = WindowOf(hi_);
    factored_h_ = -1.0;
  }

  // The window 0..hi for the dense output (the leader and the followers 1..hi; the others at
  // rest, the far field of a scenario that is not a profile).
  ActiveWindow WindowOf(std::int64_t hi) const {
    if (hi == n_) return ActiveWindow::Full(m_, false);
    ActiveWindow w(m_, false);
    w.Cover(0, hi);
    return w;
  }

  // The leader at t with the segment's acceleration.
  Drive ClockAt(double t) const {
    const LeaderState leader = scenario_.Leader(t);
    return {leader.z, leader.v, a0_};
  }

  // The leader's entries of the user's state.
  void SetLeader(std::vector<double>& y, Drive c) const {
    y[0] = c.z;
    y[static_cast<std::size_t>(m_)] = c.v;
    if (order_ == 3) y[static_cast<std::size_t>(2 * m_)] = c.a;
    if (ff_) y[static_cast<std::size_t>(3 * m_)] = 0.0;
  }

  // f = A y + B C on the followers (FamilyModel::Evaluate from the stored rows, which it would
  // rebuild for every vehicle), with C the leader's z_0, z_0', z_0''.
  void Apply(const double* __restrict y, double* __restrict f, Drive c) const {
    if (sweep_) return sweep_->Apply(y, f, c, hi_);
    const std::int64_t m = m_;
    const double* z = y;
    const double* v = y + m;
    const double* a = order_ == 3 ? y + 2 * m : zeros_.data();
    const double* u = ff_ ? y + 3 * m : nullptr;
    const double inv_h = ff_ ? 1.0 / params_.headway : 0.0;
    for (std::int64_t i = 1; i <= hi_; ++i) {
      f[i] = v[i];
      if (order_ == 3) f[m + i] = a[i];
    }
    for (std::int64_t i = 1; i <= hi_; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      double fb = 0.0;
      for (int t = 0; t < count_[ui]; ++t) {
        const std::size_t k = ui * kTerms + static_cast<std::size_t>(t);
        const std::int64_t j = j_[k];
        if (j == 0) {
          fb += cz_[k] * c.z + cv_[k] * c.v + ca_[k] * c.a;
        } else {
          fb += cz_[k] * z[j] + cv_[k] * v[j] + ca_[k] * a[j];
        }
      }
      if (order_ == 2) {
        f[m + i] = fb;
      } else if (!ff_) {
        f[2 * m + i] = -p_[ui] * a[i] + q_[ui] * fb;
      } else {
        const double feed = i == 1 ? c.a : u[i - 1];
        f[2 * m + i] = -p_[ui] * a[i] + q_[ui] * u[i];
        f[3 * m + i] = (-u[i] + fb + feed) * inv_h;
      }
    }
  }

  // f = A y + B C, and the leader's entries C' = (z_0', z_0'', 0).
  void Derivative(const std::vector<double>& y, std::vector<double>& f, Drive c) {
    Apply(y.data(), f.data(), c);
    f[0] = c.v;
    f[static_cast<std::size_t>(m_)] = c.a;
    if (order_ == 3) f[static_cast<std::size_t>(2 * m_)] = 0.0;
    if (ff_) f[static_cast<std::size_t>(3 * m_)] = 0.0;
    ++evaluations_;
  }

  // The chains' coefficients k and the banded matrix of the top rows for s = gamma h (or the
  // sweep's factors).
  bool Factor(double s) {
    if (sweep_) return sweep_->Factor(s, hi_);
    const double h = params_.headway;
    for (std::int64_t j = 1; j <= hi_; ++j) {
      const auto u = static_cast<std::size_t>(j);
      if (order_ == 2) {
        kz_[u] = s;
        kv_[u] = 1.0;
        ka_[u] = 0.0;
      } else if (!ff_) {
        ka_[u] = 1.0;
        kv_[u] = s;
        kz_[u] = s * s;
      } else {
        inv_[u] = 1.0 / (1.0 + s * p_[u]);
        ka_[u] = s * q_[u] * inv_[u];
        kv_[u] = s * ka_[u];
        kz_[u] = s * kv_[u];
      }
    }
    if (lu_.size() != hi_) lu_.Reset(hi_, params_.look_ahead, 1);
    lu_.Clear();
    for (std::int64_t i = 1; i <= hi_; ++i) {
      const auto u = static_cast<std::size_t>(i);
      double diag = 0.0, g = 0.0;
      if (order_ == 2) {
        diag = 1.0;
        g = s;
      } else if (!ff_) {
        diag = 1.0 + s * p_[u];
        g = s * q_[u];
      } else {
        diag = 1.0 + s / h;
        g = s / h;
      }
      g_[u] = g;
      lu_.at(i - 1, i - 1) += diag;
      if (ff_ && i >= 2) lu_.at(i - 1, i - 2) -= g;
      for (int t = 0; t < count_[u]; ++t) {
        const std::size_t k = u * kTerms + static_cast<std::size_t>(t);
        gz_[k] = g * cz_[k];
        gv_[k] = g * cv_[k];
        ga_[k] = g * ca_[k];
        const std::int64_t j = j_[k];
        if (j == 0 || j > hi_) continue;  // beyond the window: a one-way row's zero rear term
        const auto uj = static_cast<std::size_t>(j);
        lu_.at(i - 1, j - 1) -= gz_[k] * kz_[uj] + gv_[k] * kv_[uj] + ga_[k] * ka_[uj];
      }
    }
    return lu_.Factor();
  }

  // cur = the followers' part of (I - s A~)^{-1} (prev, c); returns the leader's part.
  Drive Solve(const double* __restrict prev, double* __restrict cur, Drive c, double s) {
    Drive d;
    d.a = c.a;
    d.v = c.v + s * d.a;
    d.z = c.z + s * d.v;
    const std::int64_t m = m_;
    const double* rz = prev;
    const double* rv = prev + m;
    const double* ra = order_ == 3 ? prev + 2 * m : nullptr;
    double* z = cur;
    double* v = cur + m;
    double* a = order_ == 3 ? cur + 2 * m : zeros_.data();
    if (sweep_) {
      sweep_->Solve(prev, cur, d);
      for (int b = 0; b < blocks_; ++b) cur[b * m] = 0.0;
      return d;
    }
    // The bases b (the states at w = 0).
    if (order_ == 2) {
      for (std::int64_t j = 1; j <= hi_; ++j) {
        z[j] = rz[j];
        v[j] = 0.0;
      }
    } else if (!ff_) {
      for (std::int64_t j = 1; j <= hi_; ++j) {
        a[j] = 0.0;
        v[j] = rv[j];
        z[j] = rz[j] + s * rv[j];
      }
    } else {
      for (std::int64_t j = 1; j <= hi_; ++j) {
        a[j] = ra[j] * inv_[static_cast<std::size_t>(j)];
        v[j] = rv[j] + s * a[j];
        z[j] = rz[j] + s * v[j];
      }
    }
    const double* top = order_ == 2 ? rv : ff_ ? prev + 3 * m : ra;
    double* w = w_.data();
    for (std::int64_t i = 1; i <= hi_; ++i) {
      const auto u = static_cast<std::size_t>(i);
      double acc = top[i];
      for (int t = 0; t < count_[u]; ++t) {
        const std::size_t k = u * kTerms + static_cast<std::size_t>(t);
        const std::int64_t j = j_[k];
        if (j == 0) {
          acc += gz_[k] * d.z + gv_[k] * d.v + ga_[k] * d.a;
        } else {
          acc += gz_[k] * z[j] + gv_[k] * v[j] + ga_[k] * a[j];
        }
      }
      if (ff_ && i == 1) acc += g_[u] * d.a;
      w[i - 1] = acc;
    }
    lu_.Solve(w);
    if (order_ == 2) {
      for (std::int64_t j = 1; j <= hi_; ++j) {
        v[j] = w[j - 1];
        z[j] = rz[j] + s * v[j];
      }
    } else if (!ff_) {
      for (std::int64_t j = 1; j <= hi_; ++j) {
        a[j] = w[j - 1];
        v[j] = rv[j] + s * a[j];
        z[j] = rz[j] + s * v[j];
      }
    } else {
      double* uu = cur + 3 * m;
      for (std::int64_t j = 1; j <= hi_; ++j) {
        const auto u = static_cast<std::size_t>(j);
        uu[j] = w[j - 1];
        a[j] = (ra[j] + s * q_[u] * uu[j]) * inv_[u];
        v[j] = rv[j] + s * a[j];
        z[j] = rz[j] + s * v[j];
      }
      uu[0] = 0.0;
    }
    for (int b = 0; b < blocks_; ++b) cur[b * m] = 0.0;
    if (order_ == 2) zeros_[0] = 0.0;
    return d;
  }

  const PlatoonParams params_;
  const Scenario& scenario_;
  const SolverOptions options_;
  const RationalMethod& method_;
  FamilyModel model_;
  std::int64_t n_, m_;
  int order_, blocks_;
  bool ff_;
  ActiveWindow window_;
  std::vector<double> y_, f_, y_new_, f_new_;
  mutable std::vector<double> g0_, g1_;
  std::vector<double> next_;
  std::array<std::vector<double>, kPoles + 1> powers_;  // W^j y, j = 1..7
  std::vector<double> zeros_, w_;
  // Per vehicle: the plant (p, q), the top row's g and the chains' k (for the current s).
  std::vector<double> p_, q_, g_, kz_, kv_, ka_, inv_;
  std::vector<int> count_;
  // Per row and term (kTerms each): the vehicle, fb's coefficients and g times them.
  std::vector<std::int64_t> j_;
  std::vector<double> cz_, cv_, ca_, gz_, gv_, ga_;
  BandLu lu_;
  std::unique_ptr<OneWaySweep> sweep_;  // one-way rows (FamilySolve::kFastest)
  // The error estimate's weights (RationalMethod::error_weights).
  const std::array<double, kPoles + 2>& est_ = method_.error_weights;
  double a0_ = 0.0, t_ = 0.0, t_new_ = 0.0;
  double factored_h_ = -1.0;
  bool factored_ok_ = false;
  bool rejected_last_ = false;
  Dense dense_;
  std::int64_t hi_ = 0, margin_ = kWindowMargin;
  double level_ = 0.0;
  std::int64_t evaluations_ = 0, solves_ = 0;
};

}  // namespace

std::unique_ptr<Stepper> MakeFamilyRationalStepper(const PlatoonParams& params,
                                                   const Scenario& scenario,
                                                   const SolverOptions& options,
                                                   FamilySolve solve) {
  return std::make_unique<FamilyRationalStepper>(params, scenario, options, solve);
}

}  // namespace platoon::rational_detail
