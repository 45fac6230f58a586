#include "platoon/simulation/rational_integrator.h"

#include <fmt/format.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "platoon/common/validation.h"
#include "platoon/linalg/tridiagonal.h"
#include "platoon/model/coupling.h"
#include "platoon/model/symbol.h"
#include "platoon/simulation/platoon_rhs.h"
#include "platoon/simulation/stepper.h"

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
// I - s M, all from the rows of the model's Coupling. Path: the error dynamics,
// y = (e, e'[, e'']) in blocks of N+1 whose entry 0 (the leader) is identically zero. Ring: the
// state (z, z'[, z'']) of all N+1 members itself.
class ErrorDynamics {
 public:
  explicit ErrorDynamics(const PlatoonParams& params)
      : n_(params.n),
        m_(params.vehicles()),
        third_(params.order == 3),
        ring_(params.topology == Topology::kCircular),
        rest_(RestingLeader()),
        rhs_(params, rest_) {
    rows_.Resize(ring_ ? m_ : n_);
  }

  std::int64_t vehicles() const { return m_; }
  const Coupling& coupling() const { return rhs_.coupling(); }

  // f = M y: PlatoonRhs with a leader at rest is exactly the path's error dynamics; on the
  // ring it is the model itself.
  void Apply(const double* y, double* f) const { rhs_.Evaluate(y, f, 0.0); }

  // Factors T(s) = diag(alpha_i) + beta Gx Lx + delta Gv Lv (the followers of the path, all of
  // the ring): order 3 has (alpha_i, beta, delta) = (1 + s a_i, s^3, s^2), order 2 (1, s^2, s).
  // With non-negative gains and frictions T(s) is strictly diagonally dominant by rows (Lx, Lv
  // have zero row sums), so Thomas' algorithm needs no pivoting.
  void Factor(double s) {
    s_ = s;
    const double beta = third_ ? s * s * s : s * s, delta = third_ ? s * s : s;
    const bool third = third_;
    coupling().Assemble(
        [&](const CouplingRow& r) {
          return Coupling::RowTerms{third ? 1.0 + s * r.friction : 1.0, beta * r.gx, delta * r.gv};
        },
        rows_.sub.data(), rows_.diag.data(), rows_.sup.data());
    FactorRows();
  }

  // The spacing errors e_p of uniform acceleration a0 of the whole path platoon:
  // M y_p + b = 0 with y_p = (e_p, 0, 0) and the forcing b of the leader's acceleration
  // (a_i a0 in the third-derivative rows for order 3, a0 in the second-derivative rows for
  // order 2), i.e. (Lx e_p)_i = b_i / gx_i. Lx on the followers is an irreducibly diagonally
  // dominant M-matrix, so Thomas needs no pivoting. Invalidates the factors of Factor().
  // Needs gx_i > 0. Returns false when a pivot of Lx rounds to zero: for rho_x > 1/2 the last
  // pivot is about ((1 - rho_x) / rho_x)^N, so the offsets are then beyond 1 / eps.
  bool SteadyErrors(double a0, double* ep) {
    coupling().Assemble(
        [](const CouplingRow&) {
          return Coupling::RowTerms{0.0, 1.0, 0.0};
        },
        rows_.sub.data(), rows_.diag.data(), rows_.sup.data());
    if (!path_lu_.Factor(rows_.sub.data(), rows_.diag.data(), rows_.sup.data(), n_)) return false;
    ep[0] = 0.0;
    for (std::int64_t i = 1; i <= n_; ++i) {
      const CouplingRow r = coupling().row(i);
      ep[i] = (third_ ? r.friction * a0 : a0) / r.gx;
    }
    path_lu_.Solve(ep + 1);
    return true;
  }

  // x = (I - s M)^{-1} r with s from the last Factor(); on the path r's leader entries must
  // be zero. Order 3: with r = (r1, r2, r3) the last block solves
  //   T(s) x3 = r3 - s Gx Lx (r1 + s r2) - s Gv Lv r2,
  // then x2 = r2 + s x3 and x1 = r1 + s x2 (no division by s, so small steps lose nothing).
  // Order 2: T(s) x2 = r2 - s Gx Lx r1, x1 = r1 + s x2.
  void Solve(const double* __restrict r, double* __restrict x) const {
    const std::int64_t m = m_, n = n_;
    const double s = s_;
    const bool third = third_;
    const double* r1 = r;
    const double* r2 = r + m;
    const double* r3 = r + 2 * m;
    double* x1 = x;
    double* x2 = x + m;
    double* out = third ? x + 2 * m : x2;  // the block T(s) solves for
    // The right-hand side is fused here rather than built with PlatoonRhs: one pass over
    // r, no temporaries, on the hottest loop of the method.
    const auto q = [&](std::int64_t k) { return r1[k] + s * r2[k]; };
    // Row i with its coupling row and left and right neighbours (ir < 0: none).
    const auto row = [&](const CouplingRow& c, std::int64_t i, std::int64_t il, std::int64_t ir) {
      const double sgx = s * c.gx, sgv = s * c.gv;
      if (ir < 0) {
        return third ? r3[i] - sgx * (c.x.diag * q(i) - c.x.left * q(il)) -
                           sgv * (c.v.diag * r2[i] - c.v.left * r2[il])
                     : r2[i] - sgx * (c.x.diag * r1[i] - c.x.left * r1[il]);
      }
      return third ? r3[i] - sgx * (c.x.diag * q(i) - c.x.left * q(il) - c.x.right * q(ir)) -
                         sgv * (c.v.diag * r2[i] - c.v.left * r2[il] - c.v.right * r2[ir])
                   : r2[i] - sgx * (c.x.diag * r1[i] - c.x.left * r1[il] - c.x.right * r1[ir]);
    };
    coupling().ForInterior(1, n - 1, [&](std::int64_t first, std::int64_t last, const auto& rows) {
      if (third) {
        for (std::int64_t i = first; i <= last; ++i) {
          const CouplingRow c = rows(i);
          const double sgx = s * c.gx, sgv = s * c.gv;
          out[i] = r3[i] - sgx * (c.x.diag * q(i) - c.x.left * q(i - 1) - c.x.right * q(i + 1)) -
                   sgv * (c.v.diag * r2[i] - c.v.left * r2[i - 1] - c.v.right * r2[i + 1]);
        }
      } else {
        for (std::int64_t i = first; i <= last; ++i) {
          const CouplingRow c = rows(i);
          const double sgx = s * c.gx;
          out[i] = r2[i] - sgx * (c.x.diag * r1[i] - c.x.left * r1[i - 1] - c.x.right * r1[i + 1]);
        }
      }
    });
    for (const Coupling::Neighbours& b : coupling().BoundaryRows()) {
      out[b.i] = row(b.row, b.i, b.left, b.right);
    }
    if (ring_) {
      ring_lu_.Solve(out);
    } else {
      path_lu_.Solve(out + 1);
      out[0] = 0.0;
    }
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

  // The solvers cannot fail on the matrices above (diagonally dominant with non-negative
  // couplings, which RationalIntegratorApplies() guarantees); a failure is a broken invariant.
  void FactorRows() {
    const bool ok =
        ring_ ? ring_lu_.Factor(rows_.sub.data(), rows_.diag.data(), rows_.sup.data(), m_)
              : path_lu_.Factor(rows_.sub.data(), rows_.diag.data(), rows_.sup.data(), n_);
    if (!ok) throw std::logic_error("rational integrator: a tridiagonal pivot vanished");
  }

  std::int64_t n_, m_;
  bool third_, ring_;
  Scenario rest_;
  PlatoonRhs rhs_;
  double s_ = 0.0;
  linalg::TridiagonalRows<double> rows_;
  linalg::ThomasLu<double> path_lu_;
  linalg::CyclicTridiagonalLu<double> ring_lu_;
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
  std::array<double, 3> mean0{};  // ring: the mean of z, z', z'' at t = base
  double base = 0.0;              // ring: the start of the segment (a jump moves the mean)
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
  double RingMean(double time, int block) const {
    const double t = time - base;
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
  if (RationalDisturbanceForcing(params, scenario) != nullptr) return false;
  for (std::int64_t i = params.topology == Topology::kCircular ? 0 : 1; i <= params.n; ++i) {
    const VehicleParams v = params.Vehicle(i);
    if (!(v.friction >= 0 && v.gx >= 0 && v.gv >= 0)) return false;
    if (scenario.kind == ScenarioKind::kProfile && !(v.gx > 0)) return false;
  }
  return true;
}

double RationalSteadyOffset(const PlatoonParams& params, const Scenario& scenario) {
  params.Validate();
  scenario.Validate(params);
  if (params.topology == Topology::kCircular || scenario.kind != ScenarioKind::kProfile ||
      !RationalIntegratorApplies(params, scenario)) {
    return 0.0;
  }
  double max_a0 = 0.0;
  for (const ProfilePoint& point : scenario.profile)
    max_a0 = std::max(max_a0, std::abs(scenario.Leader(point.t).a));
  if (max_a0 == 0.0) return 0.0;
  // e_p is linear in a0.
  ErrorDynamics dynamics(params);
  std::vector<double> ep(static_cast<std::size_t>(params.vehicles()));
  if (!dynamics.SteadyErrors(1.0, ep.data())) return HUGE_VAL;
  double worst = 0.0;
  for (double e : ep) worst = std::max(worst, std::abs(e));
  return std::isfinite(worst) ? worst * max_a0 : HUGE_VAL;
}

double RationalSymbolAbscissa(const PlatoonParams& params) {
  params.Validate();
  const std::int64_t size = params.vehicles();
  const std::int64_t modes = size / 2;  // m and N+1-m have the same real parts
  std::vector<double> phis;
  const auto add = [&](std::int64_t m) {
    phis.push_back(2.0 * std::numbers::pi * static_cast<double>(m) / static_cast<double>(size));
  };
  if (modes <= kSymbolWaves) {
    for (std::int64_t m = 1; m <= modes; ++m) add(m);
  } else {
    constexpr std::int64_t kLongest = 64;
    for (std::int64_t m = 1; m <= kLongest; ++m) add(m);
    const std::int64_t rest = kSymbolWaves - kLongest;
    for (std::int64_t k = 1; k <= rest; ++k) add(kLongest + (modes - kLongest) * k / rest);
  }
  const std::int64_t n = params.n;
  const bool identical = params.identical();
  const std::int64_t count = identical ? 1 : std::min(n, kSymbolVehicles);
  double worst = -HUGE_VAL;
  for (std::int64_t k = 0; k < count; ++k) {
    const std::int64_t i = identical ? 1 : 1 + (n - 1) * k / std::max<std::int64_t>(count - 1, 1);
    const VehicleParams v = params.Vehicle(i);
    const SymbolVehicle vehicle{v.friction, v.gx, v.gv, v.rho_x, v.rho_v, params.leader_coupling};
    for (const double phi : phis)
      worst = std::max(worst, SymbolMaxReal(vehicle, params.order, phi));
  }
  return worst;
}

double RationalNonNormality(const PlatoonParams& params) {
  params.Validate();
  // d_{i+1} / d_i = sqrt(left_{i+1} / right_i) symmetrizes the follower rows of Lx, with
  // left = 1 - rho and right = rho (the regular last row [-1, 1] has left = 1).
  double log_d = 0.0, lowest = 0.0, highest = 0.0;
  for (std::int64_t i = 1; i < params.n; ++i) {
    const double left = i + 1 == params.n ? 1.0 : 1.0 - params.Vehicle(i + 1).rho_x;
    const double right = params.Vehicle(i).rho_x;
    if (!(left > 0.0) || !(right > 0.0)) return HUGE_VAL;  // a one-way row: no symmetrizer
    log_d += 0.5 * std::log10(left / right);
    lowest = std::min(lowest, log_d);
    highest = std::max(highest, log_d);
  }
  return highest - lowest;
}

bool RationalNonNormalUnstable(const PlatoonParams& params) {
  return params.topology == Topology::kPath && RationalNonNormality(params) > kNonNormalDecades &&
         RationalSymbolAbscissa(params) > 0.0;
}

bool RationalIntegratorAccurate(const PlatoonParams& params, const Scenario& scenario,
                                const SolverOptions& options) {
  if (RationalNonNormalUnstable(params)) return false;
  return kRationalOffsetRounding * RationalSteadyOffset(params, scenario) <= options.atol;
}

namespace {

// The rational method behind the driver's Stepper interface. The state it integrates is u of
// the segment's Frame; state() and the dense steps show the user's y.
class RationalStepper final : public Stepper {
 public:
  RationalStepper(const PlatoonParams& params, const Scenario& scenario,
                  const SolverOptions& options)
      : params_(params),
        scenario_(scenario),
        options_(options),
        method_(RationalMethod::Get()),
        dynamics_(params),
        m_(params.vehicles()),
        size_(static_cast<std::size_t>(params.state_size())),
        y_(scenario.InitialState(params)) {
    for (State* v : {&u_, &f_, &u_new_, &f_new_, &y_new_, &g0_, &g1_, &next_, &estimate_,
                     &powers_[0], &powers_[1]}) {
      v->resize(size_);
    }
    // The estimate is C_7 gamma^-7 sum_j binom(7, j) (-1)^(7-j) W^j u.
    const double kappa = method_.error_constant / std::pow(method_.gamma, kPoles + 1);
    for (int j = 0; j <= kPoles + 1; ++j) {
      est_[j] = kappa * static_cast<double>(Binomial(kPoles + 1, j)) *
                ((kPoles + 1 - j) % 2 == 0 ? 1.0 : -1.0);
    }
    frame_.scenario = &scenario_;
    frame_.ring = params.topology == Topology::kCircular;
    frame_.order = params.order;
    frame_.friction = params.friction;
    for (std::int64_t i = 0; i < m_; ++i) {
      if (params.Vehicle(i).friction != params.friction) uniform_friction_ = false;
    }
    frame_.steady.assign(static_cast<std::size_t>(m_), 0.0);
  }

  const std::vector<double>& state() const override { return y_; }

  // Disturbances of this method are jumps of z'' (RationalIntegratorApplies); BeginSegment
  // follows and takes the new state into the segment's frame.
  void Jump(const std::vector<StateJump>& jumps) override {
    for (const StateJump& jump : jumps) y_[static_cast<std::size_t>(jump.index)] += jump.delta;
  }

  // A new leader segment starts at t (Leader(t) reports its acceleration): new frame.
  void BeginSegment(double t) override {
    if (frame_.ring) {
      // The ring's frame is the members' mean motion from t on (a jump moves it).
      frame_.base = t;
      for (int b = 0; b < params_.order; ++b) {
        double sum = 0.0;
        for (std::int64_t i = 0; i < m_; ++i) sum += y_[b * m_ + i];
        frame_.mean0[b] = sum / static_cast<double>(m_);
      }
      // The closed-form mean with z'' decaying like e^{-a t} solves the ring only when every
      // member has the same friction; otherwise the frame carries the uniform motion alone
      // (an exact solution for any parameters, since L 1 = 0) and u the rest.
      if (!uniform_friction_) frame_.mean0[2] = 0.0;
    }
    frame_.a0 = frame_.ring ? 0.0 : scenario_.Leader(t).a;
    if (frame_.a0 != 0.0) {
      if (!dynamics_.SteadyErrors(frame_.a0, frame_.steady.data())) {
        throw std::logic_error("rational integrator: steady errors taken where they do not exist");
      }
      factored_h_ = -1.0;
    } else {
      std::fill(frame_.steady.begin(), frame_.steady.end(), 0.0);
    }
    frame_.FromUser(t, params_.order, m_, y_.data(), u_.data());
    dynamics_.Apply(u_.data(), f_.data());
    ++evaluations_;
  }

  Trial TryStep(double t, double h, double t_new) override {
    if (h != factored_h_) {
      dynamics_.Factor(method_.gamma * h);
      factored_h_ = h;
    }
    // next = sum_j c_j W^j u and the estimate, accumulated after each solve while the new
    // power is still in cache.
    for (std::size_t k = 0; k < size_; ++k) {
      next_[k] = 0.0;
      estimate_[k] = est_[0] * u_[k];
    }
    const double* prev = u_.data();
    for (int j = 1; j <= kPoles + 1; ++j) {
      double* cur = powers_[j % 2].data();
      dynamics_.Solve(prev, cur);
      const bool in_solution = j <= kPoles;
      Accumulate(size_, cur, in_solution ? method_.c[j - 1] : 0.0, est_[j],
                 in_solution ? next_.data() : nullptr, estimate_.data());
      prev = cur;
    }
    solves_ += kPoles + 1;
    const double err = ErrorNorm(size_, u_.data(), next_.data(), estimate_.data(), options_);
    if (!(err <= 1.0)) {  // also NaN
      rejected_last_ = true;
      return {false,
              h * (std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 7.0)) : 0.2)};
    }
    std::swap(u_new_, next_);
    dynamics_.Apply(u_new_.data(), f_new_.data());
    ++evaluations_;
    frame_.ToUser(t_new, params_.order, m_, u_new_.data(), y_new_.data());
    step_.emplace(dynamics_, params_, frame_, t, t_new, u_, f_, u_new_, f_new_, y_new_, g0_, g1_);
    // Keep h when the controller asks for a small increase: the factors stay valid.
    double factor = err > 0 ? 0.9 * std::pow(err, -1.0 / 7.0) : 5.0;
    factor = std::clamp(factor, 0.2, rejected_last_ ? 1.0 : 5.0);
    if (factor >= 1.0 && factor <= 1.2) factor = 1.0;
    rejected_last_ = false;
    return {true, h * factor};
  }

  const DenseStep& step() const override { return *step_; }

  void Advance() override {
    std::swap(u_, u_new_);
    std::swap(f_, f_new_);
    std::swap(y_, y_new_);
  }

  void Report(SolverStats& stats) const override {
    stats.integrator = Integrator::kRational;
    stats.rhs_evaluations = evaluations_;
    stats.linear_solves = solves_;
  }

 private:
  const PlatoonParams params_;
  const Scenario& scenario_;
  const SolverOptions options_;
  const RationalMethod& method_;
  ErrorDynamics dynamics_;
  std::int64_t m_;
  std::size_t size_;
  State y_;  // the user's state at the current time
  State u_, f_, u_new_, f_new_, y_new_, g0_, g1_, next_, estimate_;
  // The powers W^j u, j = 1..7, alternate between two buffers.
  std::array<State, 2> powers_;
  std::array<double, kPoles + 2> est_{};
  Frame frame_;
  double factored_h_ = -1.0;
  bool rejected_last_ = false;
  bool uniform_friction_ = true;
  std::optional<RationalDenseStep> step_;
  std::int64_t evaluations_ = 0, solves_ = 0;
};

}  // namespace

const Disturbance* RationalDisturbanceForcing(const PlatoonParams& params,
                                              const Scenario& scenario) {
  for (const Disturbance& d : scenario.disturbances) {
    if (!d.OnlyJumps(params.order)) return &d;
  }
  return nullptr;
}

std::unique_ptr<Stepper> MakeRationalStepper(const PlatoonParams& params, const Scenario& scenario,
                                             const SolverOptions& options) {
  if (const Disturbance* d = RationalDisturbanceForcing(params, scenario)) {
    ThrowInvalid("integrator", "\"rational\"",
                 fmt::format("cannot integrate the time-dependent force of disturbance \"{}\" "
                             "(the method integrates jumps of z'', i.e. step and pulse of order "
                             "3, not a sine or any disturbance of order 2); use \"dopri5\"",
                             d->Text()));
  }
  if (!RationalIntegratorApplies(params, scenario)) {
    ThrowInvalid("integrator", "\"rational\"",
                 "needs friction, gx, gv >= 0 for every vehicle and, for a profile, gx > 0; use "
                 "\"dopri5\"");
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
                 fmt::format("cannot meet atol = {}: the steady spacing errors under the leader's "
                             "acceleration reach {} m, so rounding of about {} m enters every "
                             "value (rho_x > 1/2 makes them grow geometrically with N); use "
                             "\"dopri5\"",
                             FormatNumber(options.atol), FormatNumber(offset),
                             FormatNumber(kRationalOffsetRounding * offset)));
  }
  return std::make_unique<RationalStepper>(params, scenario, options);
}

}  // namespace platoon
