#include "platoon/rational_integrator.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

#include "platoon/platoon_rhs.h"
#include "platoon/validation.h"
#include "step_loop.h"

namespace platoon {
namespace {

using State = std::vector<double>;
constexpr int kPoles = RationalMethod::kPoles;

// L_n(x) and L_n'(x) by the three-term recurrence (k+1) L_{k+1} = (2k+1-x) L_k - k L_{k-1}
// and x L_n' = n (L_n - L_{n-1}).
std::pair<long double, long double> Laguerre(int n, long double x) {
  long double prev = 1.0L, cur = 1.0L - x;
  for (int k = 1; k < n; ++k) {
    const long double next = ((2 * k + 1 - x) * cur - k * prev) / (k + 1);
    prev = cur;
    cur = next;
  }
  return {cur, n * (cur - prev) / x};
}

long double Binomial(int n, int k) {
  long double r = 1.0L;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

long double Factorial(int n) {
  long double r = 1.0L;
  for (int i = 2; i <= n; ++i) r *= i;
  return r;
}

// Order conditions: with w = 1/(1 - gamma z) = sum_k gamma^k z^k, w^j has the Taylor
// coefficients binom(j+k-1, k) gamma^k, so R(z) = e^z + O(z^6) is the 6x6 linear system
// sum_j c_j binom(j+k-1, k) gamma^k = 1/k!, k = 0..5; gamma = 1/x_3 also cancels z^6.
RationalMethod Derive() {
  RationalMethod method;
  long double x = 3.0L;  // the third root of L_6 is 2.9927...
  for (int it = 0; it < 100; ++it) {
    const auto [value, slope] = Laguerre(kPoles, x);
    const long double dx = value / slope;
    x -= dx;
    if (std::abs(dx) < 1e-18L * x) break;
  }
  const long double gamma = 1.0L / x;
  using Matrix = Eigen::Matrix<long double, kPoles, kPoles>;
  using Vector = Eigen::Matrix<long double, kPoles, 1>;
  Matrix a;
  Vector rhs;
  for (int k = 0; k < kPoles; ++k) {
    for (int j = 1; j <= kPoles; ++j) a(k, j - 1) = Binomial(j + k - 1, k) * std::pow(gamma, k);
    rhs(k) = 1.0L / Factorial(k);
  }
  const Vector c = a.partialPivLu().solve(rhs);
  long double c7 = -1.0L / Factorial(kPoles + 1);
  for (int j = 1; j <= kPoles; ++j) {
    c7 += c(j - 1) * Binomial(j + kPoles, kPoles + 1) * std::pow(gamma, kPoles + 1);
  }
  method.gamma = static_cast<double>(gamma);
  for (int j = 0; j < kPoles; ++j) method.c[j] = static_cast<double>(c(j));
  method.error_constant = static_cast<double>(c7);
  return method;
}

// The linear dynamics y' = M y that the rational method integrates, and the solves with
// I - s M. Path: the error dynamics, y = (e, e'[, e'']) in blocks of N+1 whose entry 0 (the
// leader) is identically zero. Ring: the state (z, z'[, z'']) of all N+1 members itself.
class ErrorDynamics {
 public:
  explicit ErrorDynamics(const PlatoonParams& params)
      : params_(params),
        n_(params.n),
        m_(params.vehicles()),
        ring_(params.topology == Topology::kCircular),
        rest_(RestingLeader()),
        rhs_(params, rest_),
        lower_(static_cast<std::size_t>(m_)),
        inv_pivot_(static_cast<std::size_t>(m_)),
        upper_(static_cast<std::size_t>(m_)),
        correction_(ring_ ? static_cast<std::size_t>(m_) : 0) {}

  std::int64_t vehicles() const { return m_; }

  // f = M y: PlatoonRhs with a leader at rest is exactly the path's error dynamics; on the
  // ring it is the model itself.
  void Apply(const double* y, double* f) const { rhs_.Evaluate(y, f, 0.0); }

  // Factors T(s) = alpha I + beta Lx + delta Lv (followers of the path, all of the ring):
  // order 3 has (alpha, beta, delta) = (1 + s a, s^3 gx, s^2 gv), order 2 (1, s^2 gx, s gv).
  void Factor(double s) {
    s_ = s;
    const bool third = params_.order == 3;
    FactorTridiagonal(third ? 1.0 + s * params_.friction : 1.0,
                      (third ? s * s * s : s * s) * params_.gx, (third ? s * s : s) * params_.gv);
  }

  // The spacing errors e_p of uniform acceleration a0 of the whole path platoon:
  // M y_p + b = 0 with y_p = (e_p, 0, 0) and the forcing b of the leader's acceleration
  // (a a0 in the z''' rows for order 3, a0 in the z'' rows for order 2), i.e.
  // gx Lx e_p = b. Lx on the followers is an irreducibly diagonally dominant M-matrix, so
  // Thomas needs no pivoting. Invalidates the factors of Factor(). Needs gx > 0.
  void SteadyErrors(double a0, double* ep) {
    const double forcing = params_.order == 3 ? params_.friction * a0 : a0;
    FactorTridiagonal(0.0, 1.0, 0.0);
    ep[0] = 0.0;
    for (std::int64_t i = 1; i <= n_; ++i) ep[i] = forcing / params_.gx;
    TridiagonalInPlace(ep);
  }

  // x = (I - s M)^{-1} r with s from the last Factor(); on the path r's leader entries must
  // be zero. Order 3: with r = (r1, r2, r3) the last block solves
  //   T(s) x3 = r3 - s gx Lx (r1 + s r2) - s gv Lv r2,
  // then x2 = r2 + s x3 and x1 = r1 + s x2 (no division by s, so small steps lose nothing).
  // Order 2: T(s) x2 = r2 - s gx Lx r1, x1 = r1 + s x2.
  void Solve(const double* __restrict r, double* __restrict x) const {
    const std::int64_t m = m_, n = n_;
    const double s = s_;
    const double sgx = s * params_.gx, sgv = s * params_.gv;
    const double lx = 1.0 - params_.rho_x, rx = params_.rho_x;
    const double lv = 1.0 - params_.rho_v, rv = params_.rho_v;
    const bool third = params_.order == 3;
    const double* r1 = r;
    const double* r2 = r + m;
    const double* r3 = r + 2 * m;
    double* x1 = x;
    double* x2 = x + m;
    double* out = third ? x + 2 * m : x2;  // the block T(s) solves for
    // The right-hand side is fused here rather than built with PlatoonRhs: one pass over
    // r, no temporaries, on the hottest loop of the method.
    const auto q = [&](std::int64_t k) { return r1[k] + s * r2[k]; };
    // Row i of the right-hand side with left and right neighbours il, ir.
    const auto row = [&](std::int64_t i, std::int64_t il, std::int64_t ir) {
      return third ? r3[i] - sgx * (q(i) - lx * q(il) - rx * q(ir)) -
                         sgv * (r2[i] - lv * r2[il] - rv * r2[ir])
                   : r2[i] - sgx * (r1[i] - lx * r1[il] - rx * r1[ir]);
    };
    if (third) {
      for (std::int64_t i = 1; i < n; ++i) {
        out[i] = r3[i] - sgx * (q(i) - lx * q(i - 1) - rx * q(i + 1)) -
                 sgv * (r2[i] - lv * r2[i - 1] - rv * r2[i + 1]);
      }
    } else {
      for (std::int64_t i = 1; i < n; ++i) {
        out[i] = r2[i] - sgx * (r1[i] - lx * r1[i - 1] - rx * r1[i + 1]);
      }
    }
    if (ring_) {
      out[0] = row(0, n, 1);
      out[n] = row(n, n - 1, 0);
    } else {  // the tail row N has Lx = Lv = [-1, 1]
      out[n] = third ? r3[n] - sgx * (q(n) - q(n - 1)) - sgv * (r2[n] - r2[n - 1])
                     : r2[n] - sgx * (r1[n] - r1[n - 1]);
    }
    TridiagonalInPlace(out);
    if (!ring_) out[0] = 0.0;
    if (third) {
      for (std::int64_t i = 0; i <= n; ++i) x2[i] = r2[i] + s * out[i];
    }
    for (std::int64_t i = 0; i <= n; ++i) x1[i] = r1[i] + s * x2[i];
  }

 private:
  static Scenario RestingLeader() {
    Scenario rest;
    rest.leader_velocity = 0.0;
    return rest;
  }

  // alpha I + beta Lx + delta Lv; strictly diagonally dominant by rows when alpha > 0
  // (beta, delta >= 0, Lx and Lv have zero row sums), weakly but irreducibly for alpha = 0.
  // Path: rows 1..N, the tail row N with [-1, 1]. Ring: the circulant on 0..N, written as
  // T = T' + w v^T with T' tridiagonal (Sherman-Morrison; Press et al., Numerical Recipes,
  // 2.7): w = (g, 0, .., 0, T[N][0]), v = (1, 0, .., 0, T[0][N] / g), g = -diag, so T' keeps
  // its diagonal dominance.
  void FactorTridiagonal(double alpha, double beta, double delta) {
    const double diag = alpha + beta + delta;
    const double sup = -(beta * params_.rho_x + delta * params_.rho_v);
    const double sub = -(beta * (1.0 - params_.rho_x) + delta * (1.0 - params_.rho_v));
    if (!ring_) {
      FactorRange(1, n_, diag, diag, diag, sub, -(beta + delta), sup);
      return;
    }
    if (m_ == 2) {  // two members: each is the other's left and right neighbour
      pair_diag_ = diag;
      pair_off_ = sub + sup;
      return;
    }
    // T[0][N] = sub (vehicle 0's left neighbour is N), T[N][0] = sup.
    const double g = -diag;
    FactorRange(0, n_, diag - g, diag, diag - sup * sub / g, sub, sub, sup);
    std::fill(correction_.begin(), correction_.end(), 0.0);
    correction_[0] = g;
    correction_[n_] = sup;
    ThomasRange(correction_.data(), 0, n_);
    corner_ = sub / g;
    denominator_ = 1.0 + correction_[0] + corner_ * correction_[n_];
  }

  // LU factors of the tridiagonal matrix on rows first..last: diagonal diag_first, diag
  // (between) and diag_last; sub-diagonal sub (last row: sub_last); super-diagonal sup.
  void FactorRange(std::int64_t first, std::int64_t last, double diag_first, double diag,
                   double diag_last, double sub, double sub_last, double sup) {
    double pivot = first == last ? diag_last : diag_first;
    inv_pivot_[first] = 1.0 / pivot;
    upper_[first] = sup * inv_pivot_[first];
    for (std::int64_t i = first + 1; i <= last; ++i) {
      const bool at_last = i == last;
      lower_[i] = (at_last ? sub_last : sub) * inv_pivot_[i - 1];
      pivot = (at_last ? diag_last : diag) - lower_[i] * sup;
      inv_pivot_[i] = 1.0 / pivot;
      upper_[i] = sup * inv_pivot_[i];
    }
  }

  // Solves T u = b in place (u[1..N] on the path, u[0..N] on the ring).
  void TridiagonalInPlace(double* __restrict u) const {
    if (!ring_) {
      ThomasRange(u, 1, n_);
      return;
    }
    if (m_ == 2) {
      const double det = pair_diag_ * pair_diag_ - pair_off_ * pair_off_;
      const double u0 = u[0], u1 = u[1];
      u[0] = (pair_diag_ * u0 - pair_off_ * u1) / det;
      u[1] = (pair_diag_ * u1 - pair_off_ * u0) / det;
      return;
    }
    ThomasRange(u, 0, n_);
    const double factor = (u[0] + corner_ * u[n_]) / denominator_;
    const double* __restrict z = correction_.data();
    for (std::int64_t i = 0; i <= n_; ++i) u[i] -= factor * z[i];
  }

  // Thomas' forward and back sweeps on u[first..last]. Both are latency-bound recurrences,
  // so the running value stays in a register instead of going through memory.
  void ThomasRange(double* __restrict u, std::int64_t first, std::int64_t last) const {
    const double* __restrict lower = lower_.data();
    const double* __restrict inv_pivot = inv_pivot_.data();
    const double* __restrict upper = upper_.data();
    double g = u[first];
    u[first] = g * inv_pivot[first];
    for (std::int64_t i = first + 1; i <= last; ++i) {
      g = u[i] - lower[i] * g;
      u[i] = g * inv_pivot[i];
    }
    double x = u[last];
    for (std::int64_t i = last - 1; i >= first; --i) {
      x = u[i] - upper[i] * x;
      u[i] = x;
    }
  }

  PlatoonParams params_;
  std::int64_t n_, m_;
  bool ring_;
  Scenario rest_;
  PlatoonRhs rhs_;
  double s_ = 0.0;
  std::vector<double> lower_, inv_pivot_, upper_;  // indexed by vehicle
  // Ring: the correction T'^{-1} w, v's corner entry and 1 + v^T T'^{-1} w; two members:
  // the 2x2 matrix [[pair_diag, pair_off], [pair_off, pair_diag]].
  std::vector<double> correction_;
  double corner_ = 0.0, denominator_ = 1.0;
  double pair_diag_ = 0.0, pair_off_ = 0.0;
};

// The coordinates of one leader segment, on which the leader's acceleration a0 is constant:
// on the path the integrated state u relates to the user's state y by y_b = L_b(t) - u_b - p_b,
// with L = (z_0(t), z_0'(t), a0) and p = (e_p, 0, 0) the steady spacing errors under a0 (zero
// when a0 = 0), so u' = M u holds without forcing. On the ring y_b = mean_b(t) + u_b: the
// members' mean moves on its own (L 1 = 0, so mean''' = -a mean'', order 2: mean'' = 0) and
// is carried exactly, so the tolerances act on the deviations from it, as they act on the
// spacing errors of the path.
struct Frame {
  const Scenario* scenario = nullptr;
  bool ring = false;
  int order = 3;
  double friction = 0.0;
  double a0 = 0.0;
  std::array<double, 3> mean0{};  // ring: the mean of z, z', z'' at t = 0
  std::vector<double> steady;     // e_p, N+1 entries, entry 0 zero (all zero on the ring)

  // y = Offset + Sign u - steady (block 0 only).
  double Sign() const { return ring ? 1.0 : -1.0; }
  double Offset(double t, int block) const {
    if (ring) return RingMean(t, block);
    if (block == 2) return a0;  // also at the segment's end, where Leader() has the next a0
    const LeaderState leader = scenario->Leader(t);
    return block == 0 ? leader.z : leader.v;
  }

  // Order 3: mean'' = w0 e^{-a t}, mean' = v0 + w0 (1 - e^{-a t}) / a,
  // mean = z0 + v0 t + w0 (a t - (1 - e^{-a t})) / a^2 (series for small a t, t^2/2 at a = 0).
  double RingMean(double t, int block) const {
    const double z0 = mean0[0], v0 = mean0[1], w0 = order == 3 ? mean0[2] : 0.0;
    const double x = friction * t;
    const double decay = std::exp(-x);
    const double one_minus = -std::expm1(-x);                      // 1 - e^{-a t}
    const double first = friction > 0 ? one_minus / friction : t;  // integral of e^{-a s}
    const double second = std::abs(x) < 1e-3 ? t * t * (0.5 - x / 6.0 + x * x / 24.0)
                                             : (x - one_minus) / (friction * friction);
    if (block == 0) return z0 + v0 * t + w0 * second;
    if (block == 1) return v0 + w0 * first;
    return w0 * decay;
  }

  void ToUser(double t, int order, std::int64_t m, const double* u, double* y) const {
    const double sign = Sign();
    for (int b = 0; b < order; ++b) {
      const double offset = Offset(t, b);
      for (std::int64_t i = 0; i < m; ++i) {
        y[b * m + i] = offset + sign * u[b * m + i] - (b == 0 ? steady[i] : 0.0);
      }
    }
  }

  // The inverse of ToUser; on the path the leader's entries of u are zero.
  void FromUser(double t, int order, std::int64_t m, const double* y, double* u) const {
    const double sign = Sign();
    for (int b = 0; b < order; ++b) {
      const double offset = Offset(t, b);
      for (std::int64_t i = 0; i < m; ++i) {
        u[b * m + i] = sign * (y[b * m + i] - offset + (b == 0 ? steady[i] : 0.0));
      }
      if (!ring) u[b * m] = 0.0;
    }
  }
};

// Quintic Hermite basis on theta in [0, 1] for value, h * derivative and h^2 * second
// derivative at theta = 0 (first three) and theta = 1 (last three).
std::array<double, 6> HermiteBasis(double th) {
  const double t2 = th * th, t3 = t2 * th, t4 = t3 * th, t5 = t4 * th;
  return {1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5, th - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
          0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),  10.0 * t3 - 15.0 * t4 + 6.0 * t5,
          -4.0 * t3 + 7.0 * t4 - 3.0 * t5,        0.5 * (t3 - 2.0 * t4 + t5)};
}

// One accepted step in a segment's coordinates (Frame), seen through DenseStep in the
// user's quantities.
class RationalDenseStep final : public DenseStep {
 public:
  RationalDenseStep(const ErrorDynamics& dynamics, const PlatoonParams& params, const Frame& frame,
                    double t0, double t1, const State& e0, const State& f0, const State& e1,
                    const State& f1, const State& y1, State& g0, State& g1)
      : dynamics_(dynamics),
        params_(params),
        frame_(frame),
        t0_(t0),
        t1_(t1),
        e0_(e0),
        f0_(f0),
        e1_(e1),
        f1_(f1),
        y1_(y1),
        g0_(g0),
        g1_(g1) {}

  double t0() const override { return t0_; }
  double t1() const override { return t1_; }
  const std::vector<double>& end_state() const override { return y1_; }

  void PositionsAt(double t, double* z) const override {
    // The derivatives of e are f's block 0 and, since M's first block row is [0 I 0],
    // the second derivatives are f's block 1.
    const std::int64_t m = dynamics_.vehicles();
    Interpolate(t, 0, e0_.data(), f0_.data(), f0_.data() + m, e1_.data(), f1_.data(),
                f1_.data() + m, z);
  }

  void StateAt(double t, std::vector<double>& y) const override {
    const std::int64_t m = dynamics_.vehicles();
    y.resize(e1_.size());
    if (!second_derivatives_) {
      dynamics_.Apply(f0_.data(), g0_.data());
      dynamics_.Apply(f1_.data(), g1_.data());
      second_derivatives_ = true;
    }
    for (int b = 0; b < params_.order; ++b) {
      const std::int64_t o = b * m;
      Interpolate(t, b, e0_.data() + o, f0_.data() + o, g0_.data() + o, e1_.data() + o,
                  f1_.data() + o, g1_.data() + o, y.data() + o);
    }
  }

 private:
  // Block b of the user's state at t from the Hermite interpolant of u's value (p),
  // derivative (d) and second derivative (dd) at both ends.
  void Interpolate(double t, int b, const double* p0, const double* d0, const double* dd0,
                   const double* p1, const double* d1, const double* dd1, double* out) const {
    const double h = t1_ - t0_;
    const double th = std::clamp((t - t0_) / h, 0.0, 1.0);
    const std::array<double, 6> w = HermiteBasis(th);
    const double w0 = w[0], w1 = w[1] * h, w2 = w[2] * h * h;
    const double w3 = w[3], w4 = w[4] * h, w5 = w[5] * h * h;
    const double offset = frame_.Offset(t, b);
    const double sign = frame_.Sign();
    const double* steady = frame_.steady.data();
    const double with_steady = b == 0 ? 1.0 : 0.0;
    const std::int64_t m = dynamics_.vehicles();
    for (std::int64_t i = 0; i < m; ++i) {
      out[i] =
          offset - with_steady * steady[i] +
          sign * (w0 * p0[i] + w1 * d0[i] + w2 * dd0[i] + w3 * p1[i] + w4 * d1[i] + w5 * dd1[i]);
    }
  }

  const ErrorDynamics& dynamics_;
  const PlatoonParams& params_;
  const Frame& frame_;
  double t0_, t1_;
  const State& e0_;
  const State& f0_;
  const State& e1_;
  const State& f1_;
  const State& y1_;
  // M f at both ends (buffers of the integrator), computed on the first StateAt.
  State& g0_;
  State& g1_;
  mutable bool second_derivatives_ = false;
};

// next += c u (unless next is null: the last power only enters the estimate), estimate += b u.
void Accumulate(std::size_t size, const double* __restrict u, double c, double b,
                double* __restrict next, double* __restrict estimate) {
  if (next == nullptr) {
    for (std::size_t k = 0; k < size; ++k) estimate[k] += b * u[k];
    return;
  }
  for (std::size_t k = 0; k < size; ++k) {
    next[k] += c * u[k];
    estimate[k] += b * u[k];
  }
}

// max_k |estimate_k| / (atol + rtol max(|e_k|, |next_k|)); NaN propagates as a failure.
double ErrorNorm(std::size_t size, const double* __restrict e, const double* __restrict next,
                 const double* __restrict estimate, const SolverOptions& options) {
  double worst = 0.0;
  bool finite = true;
  for (std::size_t k = 0; k < size; ++k) {
    const double scale = options.atol + options.rtol * std::max(std::abs(e[k]), std::abs(next[k]));
    const double r = std::abs(estimate[k]) / scale;
    worst = r > worst ? r : worst;
    finite &= r <= HUGE_VAL;
  }
  return finite ? worst : HUGE_VAL;
}

}  // namespace

const RationalMethod& RationalMethod::Get() {
  static const RationalMethod method = Derive();
  return method;
}

std::complex<double> RationalMethod::Stability(std::complex<double> z) const {
  const std::complex<double> w = 1.0 / (1.0 - gamma * z);
  std::complex<double> sum = 0.0, power = 1.0;
  for (int j = 0; j < kPoles; ++j) {
    power *= w;
    sum += c[j] * power;
  }
  return sum;
}

bool RationalIntegratorApplies(const PlatoonParams& params, const Scenario& scenario) {
  const bool gains_ok = params.friction >= 0 && params.gx >= 0 && params.gv >= 0;
  const bool steady_ok = scenario.kind != ScenarioKind::kProfile || params.gx > 0;
  return gains_ok && steady_ok;
}

SimulationResult SimulateRational(const PlatoonParams& params, const Scenario& scenario,
                                  double t_end, const SolverOptions& options,
                                  StepObserver& observer) {
  params.Validate();
  scenario.Validate(params);
  options.Validate();
  RequirePositive("t_end", t_end);
  if (!RationalIntegratorApplies(params, scenario)) {
    ThrowInvalid("integrator", "\"rational\"",
                 "needs friction, gx, gv >= 0 and, for a profile, gx > 0; use \"dopri5\"");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const RationalMethod& method = RationalMethod::Get();
  SimulationResult result;
  result.stats.integrator = Integrator::kRational;
  ErrorDynamics dynamics(params);
  const std::int64_t m = params.vehicles();
  const auto size = static_cast<std::size_t>(params.state_size());
  const double bound = options.EffectiveBound(params);

  State y = scenario.InitialState(params);  // the user's state at t
  observer.OnStart(y);
  State u(size), f(size), u_new(size), f_new(size), y_new(size), g0(size), g1(size);
  std::int64_t evaluations = 0, solves = 0;

  // The powers W^j u, j = 1..7, alternate between two buffers; the estimate is
  // C_7 gamma^-7 sum_j binom(7, j) (-1)^(7-j) W^j u.
  std::array<State, 2> powers = {State(size), State(size)};
  State next(size), estimate(size);
  std::array<double, kPoles + 2> est{};
  const double kappa = method.error_constant / std::pow(method.gamma, kPoles + 1);
  for (int j = 0; j <= kPoles + 1; ++j) {
    est[j] = kappa * static_cast<double>(Binomial(kPoles + 1, j)) *
             ((kPoles + 1 - j) % 2 == 0 ? 1.0 : -1.0);
  }

  Frame frame;
  frame.scenario = &scenario;
  frame.ring = params.topology == Topology::kCircular;
  frame.order = params.order;
  frame.friction = params.friction;
  if (frame.ring) {
    for (int b = 0; b < params.order; ++b) {
      double sum = 0.0;
      for (std::int64_t i = 0; i < m; ++i) sum += y[b * m + i];
      frame.mean0[b] = sum / static_cast<double>(m);
    }
  }
  frame.steady.assign(static_cast<std::size_t>(m), 0.0);
  std::vector<double> stops = scenario.Breakpoints(t_end);
  stops.push_back(t_end);
  double t = 0.0;
  double h = std::min(1e-3, t_end);
  double factored_h = -1.0;
  bool rejected_last = false;
  bool stopped = false;
  for (std::size_t segment = 0; segment < stops.size() && !stopped; ++segment) {
    const double t_stop = stops[segment];
    // A new leader segment starts at t (Leader(t) reports its acceleration): new frame.
    frame.a0 = frame.ring ? 0.0 : scenario.Leader(t).a;
    if (frame.a0 != 0.0) {
      dynamics.SteadyErrors(frame.a0, frame.steady.data());
      factored_h = -1.0;
    } else {
      std::fill(frame.steady.begin(), frame.steady.end(), 0.0);
    }
    frame.FromUser(t, params.order, m, y.data(), u.data());
    dynamics.Apply(u.data(), f.data());
    ++evaluations;
    while (t < t_stop) {
      if (result.stats.steps >= options.max_steps) {
        result.status = SimulationStatus::kStepLimit;
        stopped = true;
        break;
      }
      const bool clamped = h >= t_stop - t;
      const double h_try = clamped ? t_stop - t : h;
      if (h_try != factored_h) {
        dynamics.Factor(method.gamma * h_try);
        factored_h = h_try;
      }
      // next = sum_j c_j W^j u and the estimate, accumulated after each solve while the new
      // power is still in cache.
      for (std::size_t k = 0; k < size; ++k) {
        next[k] = 0.0;
        estimate[k] = est[0] * u[k];
      }
      const double* prev = u.data();
      for (int j = 1; j <= kPoles + 1; ++j) {
        double* cur = powers[j % 2].data();
        dynamics.Solve(prev, cur);
        const bool in_solution = j <= kPoles;
        Accumulate(size, cur, in_solution ? method.c[j - 1] : 0.0, est[j],
                   in_solution ? next.data() : nullptr, estimate.data());
        prev = cur;
      }
      solves += kPoles + 1;
      const double err = ErrorNorm(size, u.data(), next.data(), estimate.data(), options);
      if (!(err <= 1.0)) {  // also NaN
        ++result.stats.rejected_steps;
        h = h_try * (std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 7.0)) : 0.2);
        rejected_last = true;
        continue;
      }
      const double t_new = clamped ? t_stop : t + h_try;
      ++result.stats.steps;
      std::swap(u_new, next);
      dynamics.Apply(u_new.data(), f_new.data());
      ++evaluations;
      frame.ToUser(t_new, params.order, m, u_new.data(), y_new.data());
      const RationalDenseStep step(dynamics, params, frame, t, t_new, u, f, u_new, f_new, y_new, g0,
                                   g1);
      observer.OnStep(step);
      const double worst = detail::MaxSpacingError(params, scenario, t_new, y_new);
      std::swap(u, u_new);
      std::swap(f, f_new);
      std::swap(y, y_new);
      t = t_new;
      // Keep h when the controller asks for a small increase: the factors stay valid.
      double factor = err > 0 ? 0.9 * std::pow(err, -1.0 / 7.0) : 5.0;
      factor = std::clamp(factor, 0.2, rejected_last ? 1.0 : 5.0);
      if (factor >= 1.0 && factor <= 1.2) factor = 1.0;
      h = clamped ? std::max(h, h_try * factor) : h_try * factor;
      rejected_last = false;
      if (detail::StopAfterStep(result, worst, bound, observer)) {
        stopped = true;
        break;
      }
    }
  }
  detail::FinishRun(result, t, evaluations, wall_start);
  result.stats.linear_solves = solves;
  return result;
}

}  // namespace platoon
