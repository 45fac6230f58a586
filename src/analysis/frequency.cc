#include "platoon/analysis/frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <utility>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/stability.h"
#include "platoon/common/validation.h"
#include "platoon/linalg/tridiagonal.h"
#include "line_fit.h"

namespace platoon {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kLn2 = std::numbers::ln2;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The largest component's magnitude: a cheap size for scaling decisions.
inline double Size(cd z) { return std::max(std::abs(z.real()), std::abs(z.imag())); }
inline cd Ldexp(cd z, std::int64_t k) {
  const int e = static_cast<int>(std::clamp<std::int64_t>(k, -4000, 4000));
  return {std::ldexp(z.real(), e), std::ldexp(z.imag(), e)};
}
// Principal value of an angle, in (-pi, pi].
inline double Principal(double a) { return std::remainder(a, 2.0 * kPi); }

// A complex number m 2^e with |m| of order one (or m = 0): the continuants of P(s) grow like
// |s|^(3N) and the norms of asymmetric platoons like e^(r N), far beyond the double range.
struct Scaled {
  cd m = 0.0;
  std::int64_t e = 0;
};

Scaled Normalized(cd m, std::int64_t e) {
  const double size = Size(m);
  if (size == 0.0 || !std::isfinite(size)) return {m, e};
  int k = 0;
  std::frexp(size, &k);
  return {Ldexp(m, -k), e + k};
}
Scaled Mul(const Scaled& a, const Scaled& b) { return Normalized(a.m * b.m, a.e + b.e); }
Scaled Div(const Scaled& a, const Scaled& b) { return Normalized(a.m / b.m, a.e - b.e); }
Scaled Add(const Scaled& a, const Scaled& b) {
  if (a.m == 0.0) return b;
  if (b.m == 0.0) return a;
  if (a.e >= b.e) return Normalized(a.m + Ldexp(b.m, b.e - a.e), a.e);
  return Normalized(Ldexp(a.m, a.e - b.e) + b.m, b.e);
}
Scaled Neg(const Scaled& a) { return {-a.m, a.e}; }

// Rescales a group of recurrence values sharing one exponent so that the largest stays near 1
// (exact: powers of two). Called after every row; the test is a few comparisons.
template <std::size_t K>
inline void Rescale(std::array<cd*, K> values, std::int64_t& exponent) {
  double size = 0.0;
  for (cd* v : values) size = std::max(size, Size(*v));
  if (size > 0x1p300 || (size < 0x1p-300 && size > 0.0)) {
    int k = 0;
    std::frexp(size, &k);
    for (cd* v : values) *v = Ldexp(*v, -k);
    exponent += k;
  }
}

// alpha(s) of eq. vehmod in the Laplace domain: s^2 (s + a) for order 3, s^2 for order 2.
inline cd AlphaOf(int order, double friction, cd s) {
  return order == 3 ? s * s * (s + friction) : s * s;
}

struct RowAt {
  cd diag, sub, sup, alpha;
};

// `alpha` is the row's sum diag + sub + sup, the part that the structured recurrences keep
// apart from the neighbours' weights: the vehicle's alpha(s), plus with leader coupling the
// leader's weights gx W + s gv W (the diagonal's extra W that no neighbour balances).
inline RowAt RowOf(const TransferFunction::Rows& r, int order, std::size_t k, cd s) {
  cd alpha = AlphaOf(order, order == 3 ? r.friction[k] : 0.0, s);
  if (r.leader_coupled) alpha += r.kx_leader[k] + s * r.kv_leader[k];
  return {alpha + r.kx_diag[k] + s * r.kv_diag[k], r.kx_sub[k] + s * r.kv_sub[k],
          r.kx_sup[k] + s * r.kv_sup[k], alpha};
}

// Identical vehicles: the roots r of r^2 - d r + e (d = diag, e = sub sup of an interior row),
// whose powers give the leading minors, theta_k = (r_+^(k+1) - r_-^(k+1)) / (r_+ - r_-), and
// t = r + sup. With zero row sums d = alpha - sub - sup, so the discriminant is alpha (alpha -
// 2 (sub + sup)) + (sub - sup)^2, free of the cancellation of d^2 - 4 e (which loses every digit
// as omega -> 0 for rho_x = 1/2); the smaller r and t come from the products r_+ r_- = e and
// t_+ t_- = sup alpha.
struct UniformRoots {
  cd big, small, diff, t_big, t_small;  // |big| >= |small|, diff = big - small
};

UniformRoots RootsOf(const RowAt& in) {
  const cd alpha = in.alpha, sub = in.sub, sup = in.sup;
  const cd d = alpha - sub - sup, e = sub * sup;
  const cd root = std::sqrt(alpha * (alpha - 2.0 * (sub + sup)) + (sub - sup) * (sub - sup));
  const cd plus = 0.5 * (d + root), minus = 0.5 * (d - root);
  const bool plus_big = std::abs(plus) >= std::abs(minus);
  UniformRoots u;
  u.big = plus_big ? plus : minus;
  if (u.big == 0.0) return u;
  u.small = e / u.big;
  u.diff = plus_big ? root : -root;
  const cd tp = 0.5 * (alpha + sup - sub + root), tm = 0.5 * (alpha + sup - sub - root);
  const bool tp_big = std::abs(tp) >= std::abs(tm);
  const cd t_big_root = tp_big ? tp : tm;  // belongs to r_+ when tp_big, else to r_-
  const cd t_other = t_big_root == 0.0 ? cd(0.0) : sup * alpha / t_big_root;
  const cd t_plus = tp_big ? t_big_root : t_other, t_minus = tp_big ? t_other : t_big_root;
  u.t_big = plus_big ? t_plus : t_minus;
  u.t_small = plus_big ? t_minus : t_plus;
  return u;
}

std::string ReasonOf(const StabilityVerdict& v) {
  if (!v.stable.has_value()) return "stability undecided: " + v.reason;
  return "not stable: " + v.reason;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Inputs and outputs

FrequencyInput FrequencyInput::Parse(std::string_view text, std::string_view field) {
  if (text == "leader") return {};
  constexpr std::string_view prefix = "disturbance:";
  if (text.substr(0, prefix.size()) == prefix) {
    const std::string_view number = text.substr(prefix.size());
    const double j = ParseNumber(field, number);
    if (!(j == std::floor(j)) || !std::isfinite(j) || j < 0 || j > 1e15) {
      ThrowInvalid(field, fmt::format("\"{}\"", text),
                   "the disturbance vehicle J in disturbance:J must be a whole number");
    }
    return {Kind::kDisturbance, static_cast<std::int64_t>(j)};
  }
  ThrowInvalid(field, fmt::format("\"{}\"", text),
               "must be \"leader\" or \"disturbance:J\" (the force on vehicle J)");
}

std::string FrequencyInput::Name() const {
  return kind == Kind::kLeader ? std::string("leader") : fmt::format("disturbance:{}", vehicle);
}

FrequencyOutput ParseFrequencyOutput(std::string_view text, std::string_view field) {
  if (text == "position") return FrequencyOutput::kPosition;
  if (text == "error") return FrequencyOutput::kError;
  if (text == "gap") return FrequencyOutput::kGap;
  ThrowInvalid(field, fmt::format("\"{}\"", text),
               "must be \"position\" (Z_i), \"error\" (Z_0 - Z_i) or \"gap\" (Z_{i-1} - Z_i)");
}

std::string_view FrequencyOutputName(FrequencyOutput output) {
  switch (output) {
    case FrequencyOutput::kPosition:
      return "position";
    case FrequencyOutput::kError:
      return "error";
    case FrequencyOutput::kGap:
      return "gap";
  }
  return "position";
}

Applicability FrequencyResponseApplies(const PlatoonParams& params, const FrequencyInput& input) {
  if (params.topology == Topology::kCircular) {
    if (input.kind == FrequencyInput::Kind::kLeader) {
      return Applicability::No("input", "\"leader\"",
                               "the leader input needs a driven leader (topology \"path\"); on "
                               "the ring use disturbance:J");
    }
    return CircularSpectrumApplies(params);
  }
  return Applicability::Yes();
}

void FrequencyOptions::Validate() const {
  const bool automatic = omega_min == 0.0 && omega_max == 0.0;
  if (!automatic) {
    RequirePositive("omega_min", omega_min);
    RequirePositive("omega_max", omega_max);
    if (!(omega_min < omega_max)) {
      ThrowInvalid("omega_min", omega_min,
                   fmt::format("must be < omega_max = {}", FormatNumber(omega_max)));
    }
  }
  if (points != 0 && (points < 2 || points > 10000000)) {
    ThrowInvalid("points", fmt::format("{}", points), "must be in [2, 1e7] (or 0: automatic)");
  }
  if (automatic != (points == 0)) {
    ThrowInvalid("points", fmt::format("{}", points),
                 "the grid is given as omega_min, omega_max and points together (all three "
                 "0 for the automatic grid)");
  }
  RequireAtLeast("dense_cap", dense_cap, 1);
  RequireAtLeast("threads", threads, 0);
}

// ---------------------------------------------------------------------------------------------
// Transfer functions

TransferFunction::TransferFunction(const PlatoonParams& params, FrequencyInput input,
                                   FrequencyOutput output)
    : params_(params), coupling_(params), input_(input), output_(output) {
  RequireApplies(FrequencyResponseApplies(params, input), "the transfer function");
  ring_ = params.topology == Topology::kCircular;
  order_ = params.order;
  const std::int64_t n = params.n;
  if (input.kind == FrequencyInput::Kind::kDisturbance) {
    const std::int64_t lo = ring_ ? 0 : 1;
    if (input.vehicle < lo || input.vehicle > n) {
      ThrowInvalid("input", fmt::format("\"{}\"", input.Name()),
                   fmt::format("the disturbance vehicle J must be in {}..N = {}..{}", lo, lo, n));
    }
  }
  const Coupling& coupling = coupling_;
  uniform_ = coupling.uniform();
  const std::size_t rows = static_cast<std::size_t>(ring_ ? n + 1 : n);
  const auto assemble = [&](auto terms, std::vector<double>& sub, std::vector<double>& diag,
                            std::vector<double>& sup) {
    sub.assign(rows, 0.0);
    diag.assign(rows, 0.0);
    sup.assign(rows, 0.0);
    coupling.Assemble<double>(terms, sub.data(), diag.data(), sup.data());
  };
  std::vector<double> unused_sub, unused_sup;
  assemble(
      [](const CouplingRow& r) {
        return Coupling::RowTerms{0.0, r.gx, 0.0};
      },
      rows_.kx_sub, rows_.kx_diag, rows_.kx_sup);
  assemble(
      [](const CouplingRow& r) {
        return Coupling::RowTerms{0.0, 0.0, r.gv};
      },
      rows_.kv_sub, rows_.kv_diag, rows_.kv_sup);
  assemble(
      [](const CouplingRow& r) {
        return Coupling::RowTerms{r.friction, 0.0, 0.0};
      },
      unused_sub, rows_.friction, unused_sup);
  // The leader's weights gx_i W and gv_i W of every follower row (path only): they add to the
  // row sums, and with the leader input they are the right-hand side's entries beyond row 1.
  rows_.leader_coupled = coupling.leader_coupling() != 0.0;
  if (rows_.leader_coupled) {
    rows_.kx_leader.resize(rows);
    rows_.kv_leader.resize(rows);
    for (std::int64_t i = 1; i <= n; ++i) {
      const CouplingRow r = coupling.row(i);
      rows_.kx_leader[static_cast<std::size_t>(i - 1)] = r.gx * r.x.leader;
      rows_.kv_leader[static_cast<std::size_t>(i - 1)] = r.gv * r.v.leader;
    }
  }

  // Pole bound: for |s| > R, ||s^-order (P(s) - s^order I)||_inf <= alpha / |s| + beta / |s|^2
  // + gamma / |s|^3 < 1 (order 3; order 2 without the friction), so P(s) is nonsingular.
  double fa = 0.0, fb = 0.0, fc = 0.0;
  for (std::size_t k = 0; k < rows; ++k) {
    fa = std::max(fa, std::abs(rows_.friction[k]));
    fb = std::max(
        fb, std::abs(rows_.kv_sub[k]) + std::abs(rows_.kv_diag[k]) + std::abs(rows_.kv_sup[k]));
    fc = std::max(
        fc, std::abs(rows_.kx_sub[k]) + std::abs(rows_.kx_diag[k]) + std::abs(rows_.kx_sup[k]));
  }
  pole_bound_ = order_ == 3 ? std::max({3.0 * fa, std::sqrt(3.0 * fb), std::cbrt(3.0 * fc)})
                            : std::max(2.0 * fb, std::sqrt(2.0 * fc));
  pole_bound_ = std::max(pole_bound_ * 1.001, 1e-6);

  if (ring_) {
    // The circulant's eigenvalues from its (equal) rows: with zero row sums (model/coupling.h),
    // lambda(phi) = sub (e^{-i phi} - 1) + sup (e^{i phi} - 1), which keeps full relative
    // accuracy for the slow modes phi -> 0.
    const std::size_t m = rows;
    unit_.resize(m);
    unit_minus_one_.resize(m);
    lambda_x_.resize(m);
    lambda_v_.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const double phi = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(m);
      const double half = std::sin(0.5 * phi);
      unit_[k] = {std::cos(phi), std::sin(phi)};
      unit_minus_one_[k] = {-2.0 * half * half, std::sin(phi)};
    }
    for (std::size_t k = 0; k < m; ++k) {
      const cd up = unit_minus_one_[k];              // e^{i phi} - 1
      const cd down = unit_minus_one_[(m - k) % m];  // e^{-i phi} - 1
      lambda_x_[k] = rows_.kx_sub[0] * down + rows_.kx_sup[0] * up;
      lambda_v_[k] = rows_.kv_sub[0] * down + rows_.kv_sup[0] * up;
    }
  }
}

cd TransferFunction::Sigma(cd s) const { return order_ == 3 ? s : cd(1.0); }

bool TransferFunction::FullColumnInput() const {
  return !ring_ && rows_.leader_coupled && input_.kind == FrequencyInput::Kind::kLeader;
}

cd TransferFunction::FromBandedSolve(cd s, std::int64_t vehicle) const {
  std::vector<cd> all;
  if (!EvaluateAll(s, all)) return {kInf, 0.0};
  return all[static_cast<std::size_t>(vehicle - first_vehicle())];
}

cd TransferFunction::HighFrequencyLimit(std::int64_t vehicle) const {
  if (input_.kind != FrequencyInput::Kind::kLeader) return 0.0;
  if (output_ == FrequencyOutput::kError) return 1.0;
  if (output_ == FrequencyOutput::kGap && vehicle == 1) return 1.0;
  return 0.0;
}

bool TransferFunction::EvaluateAll(cd s, std::vector<cd>& out) const {
  const std::int64_t n = params_.n;
  const int order = order_;
  const auto terms = [s, order](const CouplingRow& r) {
    return Coupling::BasicRowTerms<cd>{AlphaOf(order, r.friction, s), r.gx, s * r.gv};
  };
  // Per-thread workspace: the factorizations keep their storage between calls, so a sweep over
  // frequencies does not allocate (and page-fault) megabytes per point at large N.
  struct Workspace {
    linalg::TridiagonalRows<cd> p;
    std::vector<cd> z;
    linalg::PivotedTridiagonalLu<cd> lu;
    linalg::CyclicTridiagonalLu<cd, linalg::PivotedTridiagonalLu> cyclic;
  };
  thread_local Workspace w;
  linalg::TridiagonalRows<cd>& p = w.p;
  std::vector<cd>& z = w.z;
  const std::int64_t size = ring_ ? n + 1 : n;
  p.Resize(size);
  coupling_.Assemble<cd>(terms, p.sub.data(), p.diag.data(), p.sup.data());
  z.assign(static_cast<std::size_t>(size), 0.0);
  out.assign(static_cast<std::size_t>(size), 0.0);
  const cd sigma = Sigma(s);
  if (!ring_) {
    const bool leader = input_.kind == FrequencyInput::Kind::kLeader;
    // The leader's Z_0 = 1 enters row 1 through its left-neighbour entry, and with leader
    // coupling every row through its leader weights.
    if (leader) {
      z[0] = -p.sub[0];
      if (rows_.leader_coupled) {
        for (std::size_t k = 0; k < z.size(); ++k) {
          z[k] += rows_.kx_leader[k] + s * rows_.kv_leader[k];
        }
      }
    } else {
      z[static_cast<std::size_t>(input_.vehicle - 1)] = sigma;
    }
    if (!w.lu.Factor(p.sub.data(), p.diag.data(), p.sup.data(), size)) return false;
    w.lu.Solve(z.data());
    const cd z0 = leader ? 1.0 : 0.0;
    for (std::int64_t i = 1; i <= n; ++i) {
      const cd zi = z[static_cast<std::size_t>(i - 1)];
      const cd prev = i == 1 ? z0 : z[static_cast<std::size_t>(i - 2)];
      cd& o = out[static_cast<std::size_t>(i - 1)];
      switch (output_) {
        case FrequencyOutput::kPosition:
          o = zi;
          break;
        case FrequencyOutput::kError:
          o = z0 - zi;
          break;
        case FrequencyOutput::kGap:
          o = prev - zi;
          break;
      }
    }
  } else {
    // Right-hand side without its mean, so that the solution has no component along the mean
    // motion (mode 0, eigenvalue alpha(s) of the zero-row-sum circulant), whose pole at s = 0
    // would swamp the differences; the mean mode is added back in closed form.
    const cd mean = sigma / static_cast<double>(size);
    for (cd& v : z) v = -mean;
    z[static_cast<std::size_t>(input_.vehicle)] += sigma;
    if (!w.cyclic.Factor(p.sub.data(), p.diag.data(), p.sup.data(), size)) return false;
    w.cyclic.Solve(z.data());
    const cd alpha = AlphaOf(order_, params_.friction, s);
    const cd mean_mode = mean / alpha;
    for (std::int64_t i = 0; i <= n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const cd prev = z[static_cast<std::size_t>((i + n) % (n + 1))];
      switch (output_) {
        case FrequencyOutput::kPosition:
          out[k] = z[k] + mean_mode;
          break;
        case FrequencyOutput::kError:
          out[k] = z[0] - z[k];
          break;
        case FrequencyOutput::kGap:
          out[k] = prev - z[k];
          break;
      }
    }
  }
  for (const cd& v : out) {
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) return false;
  }
  return true;
}

// Path, one vehicle k. With theta_i the leading principal minors of P (rows 1..i), phi_i the
// trailing ones (rows i..N), theta_0 = phi_{N+1} = 1, the tridiagonal inverse is
//   (P^-1)_{kj} = prod_{l=j+1..k} (-sub_l) theta_{j-1} phi_{k+1} / theta_N     (k >= j),
//   (P^-1)_{kj} = prod_{l=k..j-1} (-sup_l) theta_{k-1} phi_{j+1} / theta_N     (k <  j).
// The leader input is column j = 1 times -sub_1, i.e. the product from l = 1. The minors are
// not run through the plain continuant theta_i = diag_i theta_{i-1} - sub_i sup_{i-1}
// theta_{i-2}: its rounding perturbs diag_i = alpha_i - sub_i - sup_i (zero row sums) by
// eps |diag_i|, which at low frequency, where alpha_i ~ omega^2 is tiny, is a large relative
// change of alpha_i and moves the slow modes (their Laplacian eigenvalues are ~ 1/N^2). The
// structured pairs
//   eta_i   = theta_i + sup_i theta_{i-1} = alpha_i theta_{i-1} - sub_i eta_{i-1},
//   theta_i = eta_i - sup_i theta_{i-1},
//   gamma_i = phi_i + sub_i phi_{i+1}     = alpha_i phi_{i+1} - sup_i gamma_{i+1},
//   phi_i   = gamma_i - sub_i phi_{i+1}
// never form diag_i: their rounding errors are relative perturbations of alpha_i, sub_i and
// sup_i, which keep the row sums. eta and gamma are also the gaps' numerators: Z_{k-1} - Z_k is
// a multiple of gamma_k downstream of the input and of eta_{k-1} upstream.
namespace {

// The sweeps run kLanes frequencies in lockstep: independent recurrences interleave, so the
// loop is bound by arithmetic throughput instead of the latency of one complex recurrence.
// GCC's vector extension maps a lane group onto SSE2 pairs or one AVX register.
constexpr int kLanes = 4;
typedef double Vec __attribute__((vector_size(8 * kLanes)));
typedef long long Mask __attribute__((vector_size(8 * kLanes)));

struct Lanes {
  Vec re, im;
};

// Row values of P(s) per lane.
struct LaneRow {
  Lanes alpha, sub, sup;
};

struct LaneS {
  Lanes s, s2, s3;
};

[[gnu::always_inline]] inline void RowLanes(const TransferFunction::Rows& r, int order,
                                            std::size_t k, const LaneS& s, LaneRow& out) {
  const double a = order == 3 ? r.friction[k] : 0.0;
  const double xs = r.kx_sub[k], vs = r.kv_sub[k], xu = r.kx_sup[k], vu = r.kv_sup[k];
  // alpha = s^3 + a s^2 (order 3) or s^2.
  out.alpha.re = order == 3 ? s.s3.re + a * s.s2.re : s.s2.re;
  out.alpha.im = order == 3 ? s.s3.im + a * s.s2.im : s.s2.im;
  if (r.leader_coupled) {  // the row sum, as in RowOf
    out.alpha.re += r.kx_leader[k] + s.s.re * r.kv_leader[k];
    out.alpha.im += s.s.im * r.kv_leader[k];
  }
  out.sub.re = xs + s.s.re * vs;
  out.sub.im = s.s.im * vs;
  out.sup.re = xu + s.s.re * vu;
  out.sup.im = s.s.im * vu;
}

// Per-lane exponent bookkeeping of a pair of recurrence values: rescaled by powers of two (exact)
// when their size leaves [2^-300, 2^300]. Over four rows the size changes by at most
// (|alpha| + |sub| + |sup|)^4, far inside the double range for the frequencies asked here.
[[gnu::always_inline]] inline void RescaleLanes(Lanes& x, Lanes& y, std::int64_t* exponent) {
  const Vec zero{};
  const Vec axr = x.re < zero ? -x.re : x.re, axi = x.im < zero ? -x.im : x.im;
  const Vec ayr = y.re < zero ? -y.re : y.re, ayi = y.im < zero ? -y.im : y.im;
  const Vec mx = axr > axi ? axr : axi, my = ayr > ayi ? ayr : ayi;
  const Vec size = mx > my ? mx : my;
  const Vec big = zero + 0x1p300, tiny = zero + 0x1p-300;
  const Mask out = (size > big) | ((size < tiny) & (size > zero));
  bool any = false;
  for (int l = 0; l < kLanes; ++l) any |= out[l] != 0;
  if (!any) return;
  for (int l = 0; l < kLanes; ++l) {
    if (out[l] == 0) continue;
    int k = 0;
    std::frexp(size[l], &k);
    x.re[l] = std::ldexp(x.re[l], -k);
    x.im[l] = std::ldexp(x.im[l], -k);
    y.re[l] = std::ldexp(y.re[l], -k);
    y.im[l] = std::ldexp(y.im[l], -k);
    exponent[l] += k;
  }
}

// One step of a continuant pair: y <- alpha x - near y, x <- y - far x. The forward sweep takes
// (near, far) = (sub, sup) with (x, y) = (theta, eta); the backward one (sup, sub) with
// (phi, gamma).
[[gnu::always_inline]] inline void PairRow(const Lanes& alpha, const Lanes& near, const Lanes& far,
                                           Lanes& x, Lanes& y) {
  const Vec xr = x.re, xi = x.im;
  const Vec yr = (alpha.re * xr - alpha.im * xi) - (near.re * y.re - near.im * y.im);
  const Vec yi = (alpha.re * xi + alpha.im * xr) - (near.re * y.im + near.im * y.re);
  y.re = yr;
  y.im = yi;
  x.re = yr - (far.re * xr - far.im * xi);
  x.im = yi - (far.re * xi + far.im * xr);
}

[[gnu::always_inline]] inline void ForwardRow(const LaneRow& r, Lanes& theta, Lanes& eta) {
  PairRow(r.alpha, r.sub, r.sup, theta, eta);
}

[[gnu::always_inline]] inline void BackwardRow(const LaneRow& r, Lanes& phi, Lanes& gamma) {
  PairRow(r.alpha, r.sup, r.sub, phi, gamma);
}

struct SweepRequest {
  std::int64_t n = 0;
  bool uniform = false;
  int order = 3;
  std::int64_t capture = -1;    // forward: theta and eta at this row
  std::int64_t lo = 1, hi = 0;  // forward: product of (-sub) or (-sup) over these rows
  bool product_of_sub = true;
  std::int64_t stop = 0;  // backward: rows N down to stop (none when stop > N)
  std::int64_t b = 0;     // backward: phi at this row
};

struct SweepResult {
  Scaled theta_n[kLanes], theta_c[kLanes], eta_c[kLanes], product[kLanes];
  Scaled phi_b[kLanes], gamma[kLanes];
};

Scaled LaneValue(const Lanes& x, int l, std::int64_t e) {
  return Normalized(cd(x.re[l], x.im[l]), e);
}

// Both sweeps for kLanes values of s. AVX2 and baseline clones chosen at load time; neither
// enables FMA, so both round identically.
__attribute__((target_clones("avx2", "default"))) void Sweep(const TransferFunction::Rows& rows,
                                                             const SweepRequest& q,
                                                             const cd* s_values, SweepResult& out) {
  LaneS s;
  for (int l = 0; l < kLanes; ++l) {
    const cd v = s_values[l], v2 = v * v, v3 = v2 * v;
    s.s.re[l] = v.real();
    s.s.im[l] = v.imag();
    s.s2.re[l] = v2.real();
    s.s2.im[l] = v2.imag();
    s.s3.re[l] = v3.real();
    s.s3.im[l] = v3.imag();
  }
  const std::int64_t n = q.n;
  LaneRow interior{}, row{};
  const bool hoist = q.uniform && n > 1;
  if (hoist) RowLanes(rows, q.order, 0, s, interior);
  const auto load = [&](std::int64_t i) -> const LaneRow& {
    if (hoist && i < n) return interior;
    RowLanes(rows, q.order, static_cast<std::size_t>(i - 1), s, row);
    return row;
  };
  const Vec one = Vec{} + 1.0, zero = Vec{};

  // Forward sweep. Identical vehicles: between the rows that need attention (the capture row,
  // the ends of the product range, row N) the rows are equal and the loop is the bare
  // recurrence.
  Lanes theta{one, zero}, eta{one, zero};
  std::int64_t te[kLanes] = {};
  for (int l = 0; l < kLanes; ++l) out.theta_c[l] = out.eta_c[l] = Scaled{1.0, 0};
  Scaled prod[kLanes];
  for (int l = 0; l < kLanes; ++l) prod[l] = Scaled{1.0, 0};
  std::int64_t repeated = 0;  // interior rows of identical vehicles inside the product range
  std::int64_t i = 1;
  while (i <= n) {
    if (hoist && i < n && i != q.capture) {
      // The run of equal rows up to the next row that needs attention.
      std::int64_t end = n - 1;
      if (q.capture > i) end = std::min(end, q.capture - 1);
      const std::int64_t run = end - i + 1;
      repeated += std::max<std::int64_t>(0, std::min(end, q.hi) - std::max(i, q.lo) + 1);
      std::int64_t k = 0;
      for (; k + 4 <= run; k += 4) {
        ForwardRow(interior, theta, eta);
        ForwardRow(interior, theta, eta);
        ForwardRow(interior, theta, eta);
        ForwardRow(interior, theta, eta);
        RescaleLanes(theta, eta, te);
      }
      for (; k < run; ++k) {
        ForwardRow(interior, theta, eta);
        RescaleLanes(theta, eta, te);
      }
      i = end + 1;
      continue;
    }
    const LaneRow& r = load(i);
    ForwardRow(r, theta, eta);
    RescaleLanes(theta, eta, te);
    if (i == q.capture) {
      for (int l = 0; l < kLanes; ++l) {
        out.theta_c[l] = LaneValue(theta, l, te[l]);
        out.eta_c[l] = LaneValue(eta, l, te[l]);
      }
    }
    if (i >= q.lo && i <= q.hi) {
      if (hoist && i < n) {
        ++repeated;
      } else {
        const Lanes& f = q.product_of_sub ? r.sub : r.sup;
        for (int l = 0; l < kLanes; ++l) prod[l] = Mul(prod[l], Scaled{-cd(f.re[l], f.im[l]), 0});
      }
    }
    ++i;
  }
  for (int l = 0; l < kLanes; ++l) out.theta_n[l] = LaneValue(theta, l, te[l]);
  for (int l = 0; l < kLanes; ++l) {
    const Lanes& f = q.product_of_sub ? interior.sub : interior.sup;
    Scaled base{-cd(f.re[l], f.im[l]), 0};
    Scaled power{1.0, 0};
    for (std::int64_t e = repeated; e > 0; e >>= 1) {
      if (e & 1) power = Mul(power, base);
      base = Mul(base, base);
    }
    out.product[l] = Mul(prod[l], power);
  }

  // Backward sweep.
  Lanes phi{one, zero}, gamma{zero, zero};
  std::int64_t fe[kLanes] = {};
  for (int l = 0; l < kLanes; ++l) out.phi_b[l] = Scaled{1.0, 0};
  for (std::int64_t k = n; k >= q.stop && k >= 1; --k) {
    BackwardRow(load(k), phi, gamma);
    RescaleLanes(phi, gamma, fe);
    if (k == q.b) {
      for (int l = 0; l < kLanes; ++l) out.phi_b[l] = LaneValue(phi, l, fe[l]);
    }
  }
  for (int l = 0; l < kLanes; ++l) out.gamma[l] = LaneValue(gamma, l, fe[l]);
}

}  // namespace

void TransferFunction::PathEntries(const cd* s, int count, std::int64_t k, cd* mantissa,
                                   std::int64_t* exponent) const {
  const std::int64_t n = params_.n;
  const bool leader = input_.kind == FrequencyInput::Kind::kLeader;
  const std::int64_t j = leader ? 0 : input_.vehicle;
  const bool gap = output_ == FrequencyOutput::kGap;
  enum class Form { kDownstream, kDiagonal, kUpstream };
  const Form form = k > j ? Form::kDownstream : k == j ? Form::kDiagonal : Form::kUpstream;

  SweepRequest q;
  q.n = n;
  q.uniform = uniform_;
  q.order = order_;
  if (!leader) q.capture = form == Form::kUpstream ? k - 1 : j - 1;
  if (form == Form::kDownstream) {
    q.lo = leader ? 1 : j + 1;
    q.hi = gap ? k - 1 : k;
  } else if (form == Form::kUpstream) {
    q.product_of_sub = false;
    q.lo = k;
    q.hi = j - 1;
  }
  q.b = form == Form::kDownstream ? k + 1 : j + 1;
  const bool need_gamma = gap && form == Form::kDownstream;
  q.stop = need_gamma ? k : q.b;

  for (int first = 0; first < count; first += kLanes) {
    cd lanes[kLanes];
    for (int l = 0; l < kLanes; ++l) lanes[l] = s[std::min(first + l, count - 1)];
    SweepResult r;
    Sweep(rows_, q, lanes, r);
    for (int l = 0; l < kLanes && first + l < count; ++l) {
      const Scaled sigma{Sigma(lanes[l]), 0};
      Scaled value, position;
      if (form == Form::kDownstream) {
        const Scaled lead = leader ? Scaled{1.0, 0} : Mul(sigma, r.theta_c[l]);
        value =
            Div(Mul(Mul(lead, r.product[l]), need_gamma ? r.gamma[l] : r.phi_b[l]), r.theta_n[l]);
        position = value;
      } else if (form == Form::kDiagonal) {
        position = Div(Mul(Mul(sigma, r.theta_c[l]), r.phi_b[l]), r.theta_n[l]);
        value = gap ? Neg(Div(Mul(Mul(sigma, r.phi_b[l]), r.eta_c[l]), r.theta_n[l])) : position;
      } else {
        const Scaled lead = Mul(sigma, r.product[l]);
        position = Div(Mul(Mul(lead, r.theta_c[l]), r.phi_b[l]), r.theta_n[l]);
        value = gap ? Neg(Div(Mul(Mul(lead, r.phi_b[l]), r.eta_c[l]), r.theta_n[l])) : position;
      }
      if (output_ == FrequencyOutput::kError) {
        value = leader ? Add(Scaled{1.0, 0}, Neg(position)) : Neg(position);
      }
      value = Normalized(value.m, value.e);
      mantissa[first + l] = value.m;
      exponent[first + l] = value.e;
    }
  }
}

cd TransferFunction::PathDeterminant(cd s, std::int64_t* exponent) const {
  SweepRequest q;
  q.n = params_.n;
  q.uniform = uniform_;
  q.order = order_;
  q.stop = params_.n + 1;
  q.b = params_.n + 1;
  cd lanes[kLanes];
  std::fill(lanes, lanes + kLanes, s);
  SweepResult r;
  Sweep(rows_, q, lanes, r);
  *exponent = r.theta_n[0].e;
  return r.theta_n[0].m;
}

void TransferFunction::LogMagnitudes(const double* omega, std::int64_t count, std::int64_t vehicle,
                                     double* out) const {
  if (ring_ || FullColumnInput()) {
    for (std::int64_t i = 0; i < count; ++i) out[i] = LogMagnitude(omega[i], vehicle);
    return;
  }
  cd s[kLanes], m[kLanes];
  std::int64_t e[kLanes];
  for (std::int64_t first = 0; first < count; first += kLanes) {
    const int lanes = static_cast<int>(std::min<std::int64_t>(kLanes, count - first));
    for (int l = 0; l < lanes; ++l) s[l] = cd(0.0, omega[first + l]);
    PathEntries(s, lanes, vehicle, m, e);
    for (int l = 0; l < lanes; ++l) {
      const double a = std::abs(m[l]);
      out[first + l] = std::isfinite(a) ? std::log(a) + static_cast<double>(e[l]) * kLn2 : kInf;
    }
  }
}

void TransferFunction::ScreenLogMagnitudes(const double* omega, std::int64_t count,
                                           std::int64_t vehicle, double* out) const {
  const std::int64_t n = params_.n;
  const bool closed = !ring_ && uniform_ && n >= 2 && vehicle == n &&
                      input_.kind == FrequencyInput::Kind::kLeader && !FullColumnInput();
  if (!closed) {
    LogMagnitudes(omega, count, vehicle, out);
    return;
  }
  const double nm1 = static_cast<double>(n - 1);
  for (std::int64_t i = 0; i < count; ++i) {
    const cd s(0.0, omega[i]);
    const RowAt in = RowOf(rows_, order_, 0, s);
    const RowAt last = RowOf(rows_, order_, static_cast<std::size_t>(n - 1), s);
    const UniformRoots u = RootsOf(in);
    if (u.big == 0.0 || !(std::abs(u.diff) >= 1e-6 * std::abs(u.big)) || u.small == 0.0) {
      LogMagnitudes(omega + i, 1, vehicle, out + i);
      continue;
    }
    // theta_N = big^(N-1) [a_big - (small / big)^(N-1) a_small] / (big - small), a = alpha_N r
    // - sub_N (r + sup) from row N; G_N = prod_l (-sub_l) / theta_N (position), with gamma_N =
    // alpha_N in place of -sub_N for the gap.
    const cd a_big = last.alpha * u.big - last.sub * u.t_big;
    const cd a_small = last.alpha * u.small - last.sub * u.t_small;
    const cd m = a_big - std::exp(nm1 * std::log(u.small / u.big)) * a_small;
    const cd log_theta = nm1 * std::log(u.big) + std::log(m) - std::log(u.diff);
    const cd log_lead = nm1 * std::log(-in.sub) - log_theta;
    cd log_g;
    switch (output_) {
      case FrequencyOutput::kPosition:
        log_g = log_lead + std::log(-last.sub);
        break;
      case FrequencyOutput::kGap:
        log_g = log_lead + std::log(last.alpha);
        break;
      case FrequencyOutput::kError: {
        const cd log_z = log_lead + std::log(-last.sub);
        log_g = log_z.real() < 700.0 ? std::log(1.0 - std::exp(log_z)) : log_z;
        break;
      }
    }
    if (std::isnan(log_g.real())) {
      LogMagnitudes(omega + i, 1, vehicle, out + i);
    } else {
      out[i] = log_g.real();
    }
  }
}

// Ring, one member k: Z_k = sigma / (N+1) sum_m e^{i phi_m (k - J)} / mu_m(s); the error and
// gap weights are differences of such exponentials, which vanish for the mean mode m = 0.
cd TransferFunction::RingEntry(cd s, std::int64_t k) const {
  const std::int64_t size = params_.n + 1;
  const std::int64_t j = input_.vehicle;
  const cd alpha = AlphaOf(order_, params_.friction, s);
  const auto mod = [size](std::int64_t x) { return ((x % size) + size) % size; };
  cd sum = 0.0;
  const std::int64_t first = output_ == FrequencyOutput::kPosition ? 0 : 1;
  for (std::int64_t m = first; m < size; ++m) {
    const auto mu =
        alpha + lambda_x_[static_cast<std::size_t>(m)] + s * lambda_v_[static_cast<std::size_t>(m)];
    cd w = unit_[static_cast<std::size_t>(mod(m * (k - j)))];
    if (output_ == FrequencyOutput::kGap) {
      w *= unit_minus_one_[static_cast<std::size_t>(mod(-m))];  // e^{-i phi} - 1
    } else if (output_ == FrequencyOutput::kError) {
      w *= unit_minus_one_[static_cast<std::size_t>(mod(-m * k))];  // e^{-i phi k} - 1
    }
    sum += w / mu;
  }
  return Sigma(s) * sum / static_cast<double>(size);
}

cd TransferFunction::Evaluate(cd s, std::int64_t vehicle) const {
  if (ring_) return RingEntry(s, vehicle);
  if (FullColumnInput()) return FromBandedSolve(s, vehicle);
  std::int64_t e = 0;
  cd m;
  PathEntries(&s, 1, vehicle, &m, &e);
  return Ldexp(m, e);
}

cd TransferFunction::Log(double omega, std::int64_t vehicle) const {
  const cd s(0.0, omega);
  if (ring_) return std::log(RingEntry(s, vehicle));
  if (FullColumnInput()) {
    const cd g = FromBandedSolve(s, vehicle);
    if (!std::isfinite(std::abs(g))) return {kInf, 0.0};
    return std::log(g);
  }
  std::int64_t e = 0;
  cd m;
  PathEntries(&s, 1, vehicle, &m, &e);
  if (!std::isfinite(std::abs(m))) return {kInf, 0.0};
  return std::log(m) + static_cast<double>(e) * kLn2;
}

double TransferFunction::LogMagnitude(double omega, std::int64_t vehicle) const {
  return Log(omega, vehicle).real();
}

void TransferFunction::GapRatioLogs(double omega, std::vector<double>& out) const {
  const std::int64_t n = params_.n;
  out.assign(static_cast<std::size_t>(std::max<std::int64_t>(n - 1, 0)), 0.0);
  const cd s(0.0, omega);
  if (FullColumnInput()) {
    // The gaps of every vehicle from one banded solve (this is the gap output's function).
    std::vector<cd> gaps;
    if (!EvaluateAll(s, gaps)) {
      std::fill(out.begin(), out.end(), kInf);
      return;
    }
    for (std::size_t k = 1; k < gaps.size(); ++k) {
      out[k - 1] = std::log(std::abs(gaps[k])) - std::log(std::abs(gaps[k - 1]));
    }
    return;
  }
  // G_k / G_{k-1} = -sub_{k-1} gamma_k / gamma_{k-1} (PathEntries' downstream gap formula).
  cd phi = 1.0, gamma = 0.0;
  std::int64_t fe = 0;
  double log_gamma_next = 0.0;
  for (std::int64_t i = n; i >= 1; --i) {
    const RowAt r = RowOf(rows_, order_, static_cast<std::size_t>(i - 1), s);
    gamma = r.alpha * phi - r.sup * gamma;
    phi = gamma - r.sub * phi;
    Rescale<2>({&phi, &gamma}, fe);
    const double log_gamma = std::log(std::abs(gamma)) + static_cast<double>(fe) * kLn2;
    if (i < n) {
      out[static_cast<std::size_t>(i - 1)] = std::log(std::abs(r.sub)) + log_gamma_next - log_gamma;
    }
    log_gamma_next = log_gamma;
  }
}

double TransferFunction::GapRatioLog(double omega, std::int64_t k) const {
  const std::int64_t n = params_.n;
  const cd s(0.0, omega);
  if (FullColumnInput()) {
    std::vector<double> all;
    GapRatioLogs(omega, all);
    return all[static_cast<std::size_t>(k - 2)];
  }
  cd phi = 1.0, gamma = 0.0;
  std::int64_t fe = 0;
  double log_gamma_next = 0.0;
  for (std::int64_t i = n; i >= k - 1; --i) {
    const RowAt r = RowOf(rows_, order_, static_cast<std::size_t>(i - 1), s);
    gamma = r.alpha * phi - r.sup * gamma;
    phi = gamma - r.sub * phi;
    Rescale<2>({&phi, &gamma}, fe);
    const double log_gamma = std::log(std::abs(gamma)) + static_cast<double>(fe) * kLn2;
    if (i == k - 1) return std::log(std::abs(r.sub)) + log_gamma_next - log_gamma;
    log_gamma_next = log_gamma;
  }
  return 0.0;
}

cd CircularModeTransfer(const PlatoonParams& params, std::int64_t m, cd s) {
  params.Validate();
  RequireApplies(CircularSpectrumApplies(params), "the circular modes");
  if (m < 0 || m > params.n) {
    ThrowInvalid("m", fmt::format("{}", m), fmt::format("must be in 0..N = 0..{}", params.n));
  }
  PlatoonParams ring = params;
  ring.topology = Topology::kCircular;
  const Coupling coupling(ring);
  const CouplingRow r = coupling.row(0);
  const double phi = 2.0 * kPi * static_cast<double>(m) / static_cast<double>(params.n + 1);
  const double half = std::sin(0.5 * phi);
  const cd up(-2.0 * half * half, std::sin(phi)), down(-2.0 * half * half, -std::sin(phi));
  const cd lx = -r.gx * (r.x.left * down + r.x.right * up);
  const cd lv = -r.gv * (r.v.left * down + r.v.right * up);
  const cd mu = AlphaOf(params.order, r.friction, s) + lx + s * lv;
  return (params.order == 3 ? s : cd(1.0)) / mu;
}

// ---------------------------------------------------------------------------------------------
// Stability

namespace {

// One point of the phase path of det P(j omega) (see DecideFrequencyStability).
struct PhasePoint {
  double omega = 0.0;
  bool closed = false;  // the identical-vehicle closed form, else the continuant
  // Closed form: det P = r_dom^(N-1) m / diff, m = a_dom - w a_sub, w = (r_sub / r_dom)^(N-1).
  cd r_dom, r_sub, diff, a_dom, a_sub, w, m;
  double log_w = 0.0;  // Re ln w
  // Continuant: det P = d 2^de.
  bool has_d = false;
  cd d;
  std::int64_t de = 0;
};

class PhaseTracker {
 public:
  explicit PhaseTracker(const TransferFunction& tf)
      : tf_(tf),
        n_(tf.params().n),
        order_(tf.params().order),
        closed_available_(tf.uniform() && tf.params().n >= 2) {}

  StabilityVerdict Run() {
    StabilityVerdict v;
    v.method = "argument principle";
    const double r = tf_.PoleBound();
    const double degree = static_cast<double>(order_ * n_);
    const double omega_end = 8.0 * degree * r;
    const double direct_cap = r / (16.0 * order_ * static_cast<double>(n_));
    PhasePoint cur = Direct(0.0);
    if (cur.d == 0.0) {
      v.reason = "det P(0) = 0: a pole at s = 0";
      return v;
    }
    // det P(0) is real; a negative value means an odd number of positive real poles.
    const double phase0 = cur.d.real() > 0 ? 0.0 : kPi;
    double phase = phase0;
    double h = direct_cap;
    while (cur.omega < omega_end) {
      double step = std::min(h, omega_end - cur.omega);
      bool accepted = false, decided = false;
      double increment = 0.0;
      PhasePoint next;
      if (closed_available_) {
        const PhasePoint a = cur.closed ? cur : Closed(cur.omega, nullptr);
        if (a.closed) {
          const PhasePoint b = Closed(cur.omega + step, &a);
          if (b.closed) {
            decided = true;
            accepted = AcceptClosed(a, b, &increment);
            if (accepted) next = Relabel(b);
          }
        }
      }
      if (!decided) {
        // The continuant: several steps per pole spacing below the pole bound.
        if (cur.omega < r) step = std::min(step, direct_cap);
        if (!cur.has_d) {
          const PhasePoint d = Direct(cur.omega);
          cur.d = d.d;
          cur.de = d.de;
          cur.has_d = true;
        }
        next = Direct(cur.omega + step);
        if (next.d != 0.0) {
          const cd ratio = Ldexp(next.d / cur.d, next.de - cur.de);
          accepted = std::abs(ratio - 1.0) <= 0.5;
          increment = std::arg(ratio);
        }
      }
      if (accepted) {
        phase += increment;
        NoteRate(cur.omega, next.omega, increment, &v);
        cur = next;
        h = step * (cur.omega > r ? 2.0 : 1.5);
      } else {
        h = step * 0.5;
        if (h < 1e-13 * std::max(cur.omega, r / static_cast<double>(n_))) {
          v.reason = fmt::format(
              "a pole on or within about {:.1e} rad/s of the imaginary axis near omega = {:.6g} "
              "rad/s",
              h, cur.omega);
          v.evaluations = evaluations_;
          return v;
        }
      }
    }
    // Beyond omega_end, arg(det P(j w) / (j w)^degree) stays within pi / 16 of zero.
    const double final_phase = phase - Principal(phase - degree * kPi / 2.0);
    const double count = (degree - 2.0 * (final_phase - phase0) / kPi) / 2.0;
    v.evaluations = evaluations_;
    const double rounded = std::round(count);
    if (std::abs(count - rounded) > 0.05 || rounded < 0 || rounded > degree) {
      v.reason = fmt::format(
          "the phase of det P(j omega) did not close on a whole number of quarter turns "
          "(count {:.3f})",
          count);
      return v;
    }
    v.unstable_poles = static_cast<std::int64_t>(rounded);
    v.stable = v.unstable_poles == 0;
    if (!*v.stable) {
      v.reason = fmt::format(
          "{} of the {} poles of the path platoon lie in the closed right half plane "
          "(argument principle on det P(j omega))",
          v.unstable_poles, order_ * n_);
    }
    return v;
  }

 private:
  // Local maxima of the phase rate |d arg det P / d omega| above 1e3 / omega: near-axis poles.
  void NoteRate(double a, double b, double increment, StabilityVerdict* v) {
    const double rate = std::abs(increment) / (b - a);
    const double mid = 0.5 * (a + b);
    if (rising_ && rate < last_rate_ && last_rate_ * last_mid_ > 1e3 &&
        v->near_axis_poles.size() < 100000) {
      v->near_axis_poles.push_back({last_mid_, 1.0 / last_rate_});
    }
    rising_ = rate > last_rate_;
    last_rate_ = rate;
    last_mid_ = mid;
  }
  double last_rate_ = 0.0, last_mid_ = 0.0;
  bool rising_ = false;

  PhasePoint Direct(double omega) {
    ++evaluations_;
    PhasePoint p;
    p.omega = omega;
    p.d = tf_.PathDeterminant(cd(0.0, omega), &p.de);
    p.has_d = true;
    return p;
  }

  // Closed form at omega; roots labelled by continuity with `ref` (else by magnitude). Returns
  // closed = false where the form loses accuracy (nearly double roots) or overflows.
  PhasePoint Closed(double omega, const PhasePoint* ref) {
    ++evaluations_;
    PhasePoint p;
    p.omega = omega;
    const cd s(0.0, omega);
    const TransferFunction::Rows& rows = tf_.rows();
    const RowAt in = RowOf(rows, order_, 0, s);
    const RowAt last = RowOf(rows, order_, static_cast<std::size_t>(n_ - 1), s);
    const UniformRoots u = RootsOf(in);
    if (u.big == 0.0) return p;
    const cd big = u.big, small = u.small, big_minus_small = u.diff;
    const cd t_of_big = u.t_big, t_of_small = u.t_small;
    bool dom_is_big = true;
    if (ref) dom_is_big = std::abs(big - ref->r_dom) <= std::abs(small - ref->r_dom);
    p.r_dom = dom_is_big ? big : small;
    p.r_sub = dom_is_big ? small : big;
    p.diff = dom_is_big ? big_minus_small : -big_minus_small;
    if (!(std::abs(p.diff) >= 1e-6 * std::abs(big)) || p.r_dom == 0.0) return p;
    // Row N: diag_N = alpha_N - sub_N (no follower), so diag_N r - sub_N sup = alpha_N r -
    // sub_N (r + sup).
    const cd t_dom = dom_is_big ? t_of_big : t_of_small, t_sub = dom_is_big ? t_of_small : t_of_big;
    p.a_dom = last.alpha * p.r_dom - last.sub * t_dom;
    p.a_sub = last.alpha * p.r_sub - last.sub * t_sub;
    const double nm1 = static_cast<double>(n_ - 1);
    if (p.r_sub == 0.0) {
      p.w = 0.0;
      p.log_w = -kInf;
    } else {
      const cd l = nm1 * std::log(p.r_sub / p.r_dom);
      if (l.real() > 600.0) return p;
      p.log_w = l.real();
      p.w = std::exp(l);
    }
    p.m = p.a_dom - p.w * p.a_sub;
    if (!std::isfinite(std::abs(p.m)) || p.m == 0.0) return p;
    p.closed = true;
    return p;
  }

  // Makes the larger root the dominant one at an accepted point (|w| <= 1 at a step's start).
  PhasePoint Relabel(const PhasePoint& p) {
    if (std::abs(p.r_sub) <= std::abs(p.r_dom)) return p;
    PhasePoint q = Closed(p.omega, nullptr);
    return q.closed ? q : p;
  }

  static double ArgStep(cd a, cd b) { return Principal(std::arg(b) - std::arg(a)); }
  static double LogRatio(cd a, cd b) { return std::log(std::abs(b) / std::abs(a)); }

  bool AcceptClosed(const PhasePoint& a, const PhasePoint& b, double* increment) const {
    constexpr double kTurn = kPi / 8.0;
    const double span = std::min(std::abs(a.diff), std::abs(b.diff));
    // The labels are unambiguous along the step.
    if (std::abs(b.r_dom - a.r_dom) > 0.25 * span || std::abs(b.r_sub - a.r_sub) > 0.25 * span) {
      return false;
    }
    const double d_dom = ArgStep(a.r_dom, b.r_dom);
    if (std::abs(d_dom) > kTurn || std::abs(LogRatio(a.r_dom, b.r_dom)) > 0.25) return false;
    const double d_diff = ArgStep(a.diff, b.diff);
    if (std::abs(d_diff) > kTurn || std::abs(LogRatio(a.diff, b.diff)) > 0.25) return false;
    if (std::abs(ArgStep(a.a_dom, b.a_dom)) > kTurn) return false;
    const cd wa = a.w * a.a_sub, wb = b.w * b.a_sub;
    const double m_min = std::min(std::abs(a.m), std::abs(b.m));
    if (std::abs(b.a_dom - a.a_dom) + std::abs(wb - wa) > 0.5 * m_min) return false;
    if (std::max(std::abs(wa), std::abs(wb)) > 1e-3 * m_min) {
      // (r_sub / r_dom)^(N-1) matters: its rotation is followed through arg(r_sub / r_dom).
      const double d_sub = ArgStep(a.r_sub, b.r_sub);
      if (std::abs(d_sub) > kTurn) return false;
      const double rotation = static_cast<double>(n_ - 1) * Principal(d_sub - d_dom);
      if (std::abs(rotation) > kTurn || std::abs(b.log_w - a.log_w) > 0.25) return false;
      if (std::abs(ArgStep(a.a_sub, b.a_sub)) > kTurn) return false;
    }
    *increment = static_cast<double>(n_ - 1) * d_dom + ArgStep(a.m, b.m) - d_diff;
    return true;
  }

  const TransferFunction& tf_;
  std::int64_t n_;
  int order_;
  bool closed_available_;
  std::int64_t evaluations_ = 0;
};

StabilityVerdict DensePathStability(const PlatoonParams& params, std::int64_t cap) {
  StabilityVerdict v;
  v.method = "dense spectrum";
  if (params.n > cap) {
    v.reason = fmt::format("N = {} exceeds dense_cap = {} for the dense spectrum", params.n, cap);
    return v;
  }
  const PathSpectrum spectrum = ComputePathSpectrum(params, cap);
  v.max_real = spectrum.max_real;
  std::int64_t count = 0;
  for (const cd& e : spectrum.eigenvalues) {
    count += e.real() >= 0.0 ? 1 : 0;
    if (e.imag() > 0 && -e.real() < 1e-3 * e.imag()) {
      v.near_axis_poles.push_back({e.imag(), std::max(-e.real(), 1e-16 * e.imag())});
    }
  }
  v.unstable_poles = count;
  v.stable = count == 0;
  if (count > 0) {
    v.reason = fmt::format("{} eigenvalues of the path system have Re >= 0 (max Re = {:.6g})",
                           count, spectrum.max_real);
  }
  return v;
}

}  // namespace

StabilityVerdict DecideFrequencyStability(const PlatoonParams& params, const FrequencyInput& input,
                                          FrequencyOutput output, const FrequencyOptions& options) {
  options.Validate();
  const TransferFunction tf(params, input, output);
  if (tf.ring()) {
    StabilityVerdict v;
    v.method = "circular modes";
    const double max_real = CircularMaxReal(params);
    v.max_real = max_real;
    std::int64_t count = 0;
    for (const CircularMode& mode : CircularSpectrum(params)) {
      if (mode.m == 0) continue;
      for (int r = 0; r < params.order; ++r) {
        const cd nu = mode.nu[static_cast<std::size_t>(r)];
        count += nu.real() >= 0.0 ? 1 : 0;
        if (nu.imag() > 0 && -nu.real() < 1e-3 * nu.imag()) {
          v.near_axis_poles.push_back({nu.imag(), std::max(-nu.real(), 1e-16 * nu.imag())});
        }
      }
    }
    v.unstable_poles = count;
    v.stable = max_real < 0.0;
    if (!*v.stable) {
      v.reason = fmt::format(
          "{} roots of the non-trivial circular modes have Re >= 0 (max Re = "
          "{:.6g}, eq. chareqNoPlug)",
          count, max_real);
    } else if (output == FrequencyOutput::kPosition) {
      v.stable = false;
      v.unstable_poles = 1;
      v.reason =
          "the ring's mean motion (mode m = 0) has a pole at s = 0 in the position response "
          "(use the error or gap output)";
    }
    return v;
  }
  switch (options.stability) {
    case StabilityMethod::kDense:
      return DensePathStability(params, options.dense_cap);
    case StabilityMethod::kArgument:
      return PhaseTracker(tf).Run();
    case StabilityMethod::kAuto:
      break;
  }
  const double work = static_cast<double>(params.order) * static_cast<double>(params.n) *
                      static_cast<double>(params.n);
  if (!tf.uniform() && work > 5e7) {
    StabilityVerdict v;
    v.method = "argument principle";
    v.reason = fmt::format(
        "not decided for per-vehicle parameters with order N^2 = {:.3g} > 5e7 (the count costs "
        "O(N^2)); ask for the method explicitly",
        work);
    return v;
  }
  return PhaseTracker(tf).Run();
}

// ---------------------------------------------------------------------------------------------
// H-infinity norms

std::vector<double> FrequencyGrid(const TransferFunction& tf, const FrequencyOptions& options) {
  options.Validate();
  double lo = options.omega_min, hi = options.omega_max;
  std::int64_t points = options.points;
  if (points == 0) {
    const TransferFunction::Rows& rows = tf.rows();
    double gx_min = kInf, a_max = 0.0;
    for (std::size_t k = 0; k < rows.kx_diag.size(); ++k) {
      if (rows.kx_diag[k] > 0) gx_min = std::min(gx_min, rows.kx_diag[k]);
      a_max = std::max(a_max, rows.friction[k]);
    }
    if (!std::isfinite(gx_min)) gx_min = 1.0;
    const double scale =
        tf.params().order == 3 && a_max > 0 ? std::sqrt(gx_min / a_max) : std::sqrt(gx_min);
    const double lowest = kPi / (2.0 * static_cast<double>(tf.params().n)) * scale;
    lo = 0.01 * lowest;
    hi = 4.0 * tf.PoleBound();
    if (!(hi > lo)) hi = 1e4 * lo;
    points = static_cast<std::int64_t>(std::ceil(250.0 * std::log10(hi / lo))) + 1;
  }
  std::vector<double> grid(static_cast<std::size_t>(points));
  const double a = std::log(lo), b = std::log(hi);
  for (std::int64_t i = 0; i < points; ++i) {
    grid[static_cast<std::size_t>(i)] =
        i == points - 1
            ? hi
            : std::exp(a + (b - a) * static_cast<double>(i) / static_cast<double>(points - 1));
  }
  grid[0] = lo;
  return grid;
}

namespace {

// Brent's minimization (R. P. Brent, Algorithms for Minimization without Derivatives, 1973,
// ch. 5: golden section with parabolic interpolation) of f on [a, b] from the interior or end
// point x with known fx, to |x - x*| <= rel |x| + abs_tol. Written as a state machine that
// proposes one point at a time, so that many searches can share batched evaluations.
class BrentSearch {
 public:
  BrentSearch(double a, double b, double x, double fx, double rel, double abs_tol)
      : a_(a), b_(b), x_(x), w_(x), v_(x), fx_(fx), fw_(fx), fv_(fx), rel_(rel), abs_(abs_tol) {
    Next();
  }
  bool done() const { return done_; }
  double proposal() const { return u_; }
  double x() const { return x_; }
  double fx() const { return fx_; }
  // f'' from the parabola through the last three distinct points (0 when unknown).
  double curvature() const {
    if (x_ == w_ || x_ == v_ || w_ == v_) return 0.0;
    return 2.0 * ((fv_ - fx_) / (v_ - x_) - (fw_ - fx_) / (w_ - x_)) / (v_ - w_);
  }

  void Feed(double fu) {
    const double u = u_;
    if (fu <= fx_) {
      (u < x_ ? b_ : a_) = x_;
      v_ = w_;
      fv_ = fw_;
      w_ = x_;
      fw_ = fx_;
      x_ = u;
      fx_ = fu;
    } else {
      (u < x_ ? a_ : b_) = u;
      if (fu <= fw_ || w_ == x_) {
        v_ = w_;
        fv_ = fw_;
        w_ = u;
        fw_ = fu;
      } else if (fu <= fv_ || v_ == x_ || v_ == w_) {
        v_ = u;
        fv_ = fu;
      }
    }
    Next();
  }

 private:
  void Next() {
    static constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
    const double m = 0.5 * (a_ + b_);
    double tol = rel_ * std::abs(x_) + abs_;
    // Where the parabola through x, w, v shows the curvature f'' of the minimum, locating x to
    // h changes f by f'' h^2 / 2: a value tolerance of 1e-10 f needs only h = sqrt(2e-10 f /
    // f''), which for broad peaks is far above the frequency tolerance.
    const double c = curvature();
    if (c > 0 && fx_ > 0) tol = std::max(tol, std::sqrt(2e-10 * fx_ / c));
    const double t2 = 2.0 * tol;
    if (std::abs(x_ - m) <= t2 - 0.5 * (b_ - a_) || ++iterations_ > 200) {
      done_ = true;
      return;
    }
    double p = 0.0, q = 0.0, r = 0.0;
    if (std::abs(e_) > tol) {
      r = (x_ - w_) * (fx_ - fv_);
      q = (x_ - v_) * (fx_ - fw_);
      p = (x_ - v_) * q - (x_ - w_) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      r = e_;
      e_ = d_;
    }
    if (std::abs(p) < std::abs(0.5 * q * r) && p > q * (a_ - x_) && p < q * (b_ - x_)) {
      d_ = p / q;  // parabolic step
      const double u = x_ + d_;
      if (u - a_ < t2 || b_ - u < t2) d_ = x_ < m ? tol : -tol;
    } else {
      e_ = (x_ < m ? b_ : a_) - x_;  // golden section step
      d_ = kGolden * e_;
    }
    u_ = x_ + (std::abs(d_) >= tol ? d_ : (d_ > 0.0 ? tol : -tol));
  }

  double a_, b_, x_, w_, v_, fx_, fw_, fv_;
  double rel_, abs_;
  double d_ = 0.0, e_ = 0.0, u_ = 0.0;
  int iterations_ = 0;
  bool done_ = false;
};

struct Peak {
  double log_value = -kInf;
  double omega = 0.0;
};

// The largest of the sampled ln|h| (values g on grid) after refining every local maximum
// inside its two grid intervals; `log_at(omegas, values)` evaluates ln|h| at a batch of
// frequencies. Local maxima within rounding noise of both neighbours (1e-12 in ln) are plateaus
// and are not refined. The objective is |h|^-2 relative to the sampled peak, which is quadratic
// in omega next to a lightly damped pole, so that Brent's parabolic steps converge at once.
// With `polish`, `log_at` is a faster approximation used for the whole search (the closed form
// of a platoon of polish_size vehicles); the peaks close to the largest are then polished with
// `exact_at` in windows of +-20 estimated widths, and only exact values are reported.
template <class LogAt, class ExactAt>
Peak RefineMaxima(const std::vector<double>& grid, const std::vector<double>& g,
                  const std::vector<StabilityVerdict::NearAxisPole>& poles, LogAt&& log_at,
                  ExactAt&& exact_at, bool polish, std::int64_t polish_size,
                  std::int64_t* evaluations) {
  Peak best;
  const std::size_t n = g.size();
  double sampled = -kInf;
  std::size_t arg = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (g[j] > sampled) sampled = g[j], arg = j;
  }
  double spacing = 0.0;  // the largest relative grid spacing
  for (std::size_t j = 1; j < n; ++j) spacing = std::max(spacing, grid[j] / grid[j - 1] - 1.0);
  const double margin = std::log(100.0 * std::sqrt(1.0 + std::pow(spacing / 2e-3, 2)));
  // The grid samples may come from a cheaper screening (a banded solve for all vehicles): the
  // local maxima (and the largest sample) are evaluated with log_at before their searches
  // start.
  std::vector<std::size_t> centres_j;
  for (std::size_t j = 0; j < n; ++j) {
    const double left = j > 0 ? g[j - 1] : -kInf;
    const double right = j + 1 < n ? g[j + 1] : -kInf;
    const bool maximum = g[j] >= left && g[j] >= right && g[j] - std::min(left, right) >= 1e-12 &&
                         std::isfinite(g[j]);
    // Which local maxima can matter: a peak of a pole with damping sigma >= 1e-3 omega (the
    // closer ones have their own windows below) is sampled within half a grid spacing d of its
    // top, at no less than 1 / sqrt(1 + (d / 2 sigma)^2) of its height. A local maximum more
    // than 100 times that factor below the largest sample cannot hold the supremum.
    if ((maximum && g[j] >= sampled - margin) || j == arg) centres_j.push_back(j);
  }
  std::vector<double> at(centres_j.size()), exact(centres_j.size());
  for (std::size_t c = 0; c < centres_j.size(); ++c) at[c] = grid[centres_j[c]];
  if (!at.empty()) log_at(at, exact);
  *evaluations += static_cast<std::int64_t>(at.size());
  std::vector<BrentSearch> searches;
  std::vector<double> refs;
  for (std::size_t c = 0; c < centres_j.size(); ++c) {
    const std::size_t j = centres_j[c];
    if (!polish && exact[c] > best.log_value) best = {exact[c], grid[j]};
    if (!std::isfinite(exact[c])) continue;
    searches.emplace_back(grid[j > 0 ? j - 1 : 0], grid[j + 1 < n ? j + 1 : n - 1], grid[j], 1.0,
                          1e-11, 1e-300);
    refs.push_back(exact[c]);
  }
  // Windows of +-20 dampings around the near-axis poles inside the grid's range, from their
  // centres (evaluated first).
  std::vector<double> centres, centre_values;
  for (const StabilityVerdict::NearAxisPole& pole : poles) {
    if (pole.omega > grid.front() && pole.omega < grid.back()) centres.push_back(pole.omega);
  }
  centre_values.resize(centres.size());
  if (!centres.empty()) log_at(centres, centre_values);
  *evaluations += static_cast<std::int64_t>(centres.size());
  for (std::size_t i = 0, c = 0; i < poles.size(); ++i) {
    const StabilityVerdict::NearAxisPole& pole = poles[i];
    if (!(pole.omega > grid.front() && pole.omega < grid.back())) continue;
    const double value = centre_values[c++];
    if (!std::isfinite(value)) continue;
    if (!polish && value > best.log_value) best = {value, pole.omega};
    const double half = 20.0 * pole.damping;
    searches.emplace_back(std::max(pole.omega - half, 0.5 * pole.omega), pole.omega + half,
                          pole.omega, 1.0, 1e-11, 1e-300);
    refs.push_back(value);
  }
  const auto run = [&](std::vector<BrentSearch>& list, const std::vector<double>& ref, auto&& at) {
    std::vector<double> omegas, values;
    std::vector<std::size_t> active;
    for (;;) {
      omegas.clear();
      active.clear();
      for (std::size_t i = 0; i < list.size(); ++i) {
        if (list[i].done()) continue;
        active.push_back(i);
        omegas.push_back(list[i].proposal());
      }
      if (active.empty()) break;
      values.resize(omegas.size());
      at(omegas, values);
      *evaluations += static_cast<std::int64_t>(omegas.size());
      for (std::size_t k = 0; k < active.size(); ++k) {
        list[active[k]].Feed(std::exp(-2.0 * (values[k] - ref[active[k]])));
      }
    }
  };
  run(searches, refs, log_at);
  if (!polish) {
    for (std::size_t i = 0; i < searches.size(); ++i) {
      const double value = refs[i] - 0.5 * std::log(searches[i].fx());
      if (value > best.log_value) best = {value, searches[i].x()};
    }
    return best;
  }
  double top = -kInf;
  std::vector<double> found(searches.size());
  for (std::size_t i = 0; i < searches.size(); ++i) {
    found[i] = refs[i] - 0.5 * std::log(searches[i].fx());
    top = std::max(top, found[i]);
  }
  std::vector<BrentSearch> polishing;
  std::vector<double> starts, exact_refs;
  // The closed form's relative error next to a resonance grows like N eps |G| (~1e-6 at N =
  // 10^5): every peak that close to the top is polished.
  const double n_f = static_cast<double>(polish_size);
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < searches.size(); ++i) {
    if (found[i] >= top - (1e-4 + 1e-13 * n_f * n_f)) chosen.push_back(i);
  }
  for (std::size_t i : chosen) starts.push_back(searches[i].x());
  exact_refs.resize(starts.size());
  if (!starts.empty()) exact_at(starts, exact_refs);
  *evaluations += static_cast<std::int64_t>(starts.size());
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const BrentSearch& s = searches[chosen[c]];
    const double x = s.x(), curvature = s.curvature();
    // f = (|G(x)| / |G|)^2 ~ 1 + ((omega - x) / width)^2 next to the peak.
    const double width = curvature > 0 ? std::sqrt(2.0 * s.fx() / curvature) : 1e-3 * x;
    const double half = std::max(20.0 * width, 1e-9 * x);
    if (exact_refs[c] > best.log_value) best = {exact_refs[c], x};
    polishing.emplace_back(std::max(grid.front(), x - half), std::min(grid.back(), x + half), x,
                           1.0, 1e-11, 1e-300);
  }
  run(polishing, exact_refs, exact_at);
  for (std::size_t c = 0; c < polishing.size(); ++c) {
    const double value = exact_refs[c] - 0.5 * std::log(polishing[c].fx());
    if (value > best.log_value) best = {value, polishing[c].x()};
  }
  return best;
}

// ln |G| of `vehicle` at count frequencies, split over up to `threads` threads in contiguous
// chunks of whole lane groups. Every value is computed exactly as on one thread, so the result
// does not depend on the thread count. Small jobs stay on the calling thread.
void ParallelLogMagnitudes(const TransferFunction& tf, std::int64_t vehicle, const double* omega,
                           std::int64_t count, double* out, int threads) {
  const double work = static_cast<double>(count) * static_cast<double>(tf.last_vehicle());
  const std::int64_t groups = (count + 3) / 4;
  const int t = static_cast<int>(std::min<std::int64_t>(threads, groups));
  if (t <= 1 || work < 2e5) {
    tf.LogMagnitudes(omega, count, vehicle, out);
    return;
  }
  std::vector<std::thread> pool;
  for (int k = 0; k < t; ++k) {
    const std::int64_t first = std::min(count, groups * k / t * 4);
    const std::int64_t last = std::min(count, groups * (k + 1) / t * 4);
    if (first >= last) continue;
    pool.emplace_back(
        [&, first, last] { tf.LogMagnitudes(omega + first, last - first, vehicle, out + first); });
  }
  for (std::thread& th : pool) th.join();
}

// `screened`: ln |G| of the vehicle on the grid from a banded solve for all vehicles (many
// vehicles asked), else empty and computed here.
VehicleNorm NormOf(const TransferFunction& tf, std::int64_t vehicle,
                   const std::vector<double>& grid, std::vector<double> screened,
                   const std::vector<StabilityVerdict::NearAxisPole>& poles, int threads,
                   std::int64_t* evaluations) {
  std::vector<double> g = std::move(screened);
  const bool closed = tf.uniform() && !tf.ring() && vehicle == tf.last_vehicle() &&
                      tf.input().kind == FrequencyInput::Kind::kLeader && tf.last_vehicle() >= 2 &&
                      !tf.rows().leader_coupled;
  const auto exact = [&](const std::vector<double>& w, std::vector<double>& out) {
    ParallelLogMagnitudes(tf, vehicle, w.data(), static_cast<std::int64_t>(w.size()), out.data(),
                          threads);
  };
  const auto screen = [&](const std::vector<double>& w, std::vector<double>& out) {
    tf.ScreenLogMagnitudes(w.data(), static_cast<std::int64_t>(w.size()), vehicle, out.data());
  };
  if (g.empty()) {
    g.resize(grid.size());
    if (closed) {
      screen(grid, g);
    } else {
      exact(grid, g);
    }
    *evaluations += static_cast<std::int64_t>(grid.size());
  }
  // Identical vehicles, last vehicle: the whole search runs on the O(1) closed form, and the
  // peaks it finds are polished exactly.
  Peak best =
      closed ? RefineMaxima(grid, g, poles, screen, exact, true, tf.last_vehicle(), evaluations)
             : RefineMaxima(grid, g, poles, exact, exact, false, 0, evaluations);
  const double at_zero = std::log(std::abs(tf.Evaluate(cd(0.0, 0.0), vehicle)));
  ++*evaluations;
  if (at_zero > best.log_value) best = {at_zero, 0.0};
  const double at_inf = std::log(std::abs(tf.HighFrequencyLimit(vehicle)));
  if (at_inf >= best.log_value) best = {at_inf, kInf};
  VehicleNorm norm;
  norm.vehicle = vehicle;
  norm.log_hinf_norm = best.log_value;
  norm.peak_frequency = best.omega;
  if (best.log_value < 709.0) norm.hinf_norm = std::exp(best.log_value);
  return norm;
}

}  // namespace

namespace {

// ||G_k / G_{k-1}||_inf for k = 2..N (see ComputeHinf). One backward sweep gives every ratio at
// one frequency, so the search shares sweeps between vehicles: the grid, then 16 log-spaced
// points inside the two grid intervals of every local maximum of any ratio (the ratios of the
// interior vehicles are nearly the same function, so their maxima share brackets), and
// finally Brent's method on the eight largest peaks.
StringStability LocalStringStability(const TransferFunction& tf, const std::vector<double>& grid,
                                     std::int64_t* evaluations) {
  const std::size_t count = static_cast<std::size_t>(tf.last_vehicle() - 1);
  const std::size_t points = grid.size();
  std::vector<Peak> peaks(count);
  std::vector<char> bracket(points, 0);
  std::vector<double> prev(count, -kInf), cur, next;
  const auto note = [&](const std::vector<double>& values, double omega) {
    for (std::size_t k = 0; k < count; ++k) {
      if (values[k] > peaks[k].log_value) peaks[k] = {values[k], omega};
    }
  };
  for (std::size_t j = 0; j <= points; ++j) {
    if (j < points) {
      tf.GapRatioLogs(grid[j], next);
      ++*evaluations;
      note(next, grid[j]);
    } else {
      next.assign(count, -kInf);
    }
    if (j >= 1) {
      for (std::size_t k = 0; k < count && !bracket[j - 1]; ++k) {
        if (cur[k] >= prev[k] && cur[k] >= next[k] && cur[k] - std::min(prev[k], next[k]) > 1e-12) {
          bracket[j - 1] = 1;
        }
      }
      prev.swap(cur);
    }
    cur.swap(next);
  }
  constexpr int kSub = 16;
  std::vector<double> values;
  for (std::size_t j = 0; j < points; ++j) {
    if (!bracket[j]) continue;
    const double a = std::log(grid[j > 0 ? j - 1 : 0]);
    const double b = std::log(grid[std::min(j + 1, points - 1)]);
    for (int i = 1; i <= kSub; ++i) {
      const double omega = std::exp(a + (b - a) * i / (kSub + 1.0));
      tf.GapRatioLogs(omega, values);
      ++*evaluations;
      note(values, omega);
    }
  }
  // The sub-grid spacing in ln omega (at most), the half width of the final brackets.
  const double spacing = 2.0 * (std::log(grid.back()) - std::log(grid.front())) /
                         static_cast<double>(std::max<std::size_t>(points - 1, 1)) / (kSub + 1.0);
  std::vector<std::size_t> order(count);
  for (std::size_t k = 0; k < count; ++k) order[k] = k;
  const std::size_t top = std::min<std::size_t>(8, count);
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(top), order.end(),
                    [&](std::size_t x, std::size_t y) {
                      return peaks[x].log_value > peaks[y].log_value ||
                             (peaks[x].log_value == peaks[y].log_value && x < y);
                    });
  for (std::size_t t = 0; t < top; ++t) {
    const std::size_t k = order[t];
    const std::int64_t vehicle = static_cast<std::int64_t>(k) + 2;
    const double center = peaks[k].omega, ref = peaks[k].log_value;
    if (!std::isfinite(ref)) continue;
    const double lo = std::max(grid.front(), center * std::exp(-spacing));
    const double hi = std::min(grid.back(), center * std::exp(spacing));
    BrentSearch search(lo, hi, center, 1.0, 1e-11, 1e-300);
    while (!search.done()) {
      ++*evaluations;
      search.Feed(std::exp(-2.0 * (tf.GapRatioLog(search.proposal(), vehicle) - ref)));
    }
    const double value = ref - 0.5 * std::log(search.fx());
    if (value > peaks[k].log_value) peaks[k] = {value, search.x()};
  }
  std::size_t worst = 0;
  for (std::size_t k = 1; k < count; ++k) {
    if (peaks[k].log_value > peaks[worst].log_value) worst = k;
  }
  StringStability s;
  s.worst_vehicle = static_cast<std::int64_t>(worst) + 2;
  s.worst_value = std::exp(peaks[worst].log_value);
  s.worst_frequency = peaks[worst].omega;
  s.stable = s.worst_value <= 1.0;
  return s;
}

}  // namespace

HinfResult ComputeHinf(const PlatoonParams& params, const FrequencyInput& input,
                       FrequencyOutput output, const std::vector<std::int64_t>& vehicles,
                       const FrequencyOptions& options) {
  options.Validate();
  const TransferFunction tf(params, input, output);
  std::vector<std::int64_t> list =
      vehicles.empty() ? std::vector<std::int64_t>{params.n} : vehicles;
  for (std::int64_t v : list) {
    if (v < tf.first_vehicle() || v > tf.last_vehicle()) {
      ThrowInvalid("vehicles", fmt::format("{}", v),
                   fmt::format("must be in {}..{}", tf.first_vehicle(), tf.last_vehicle()));
    }
  }
  HinfResult result;
  const int threads = options.threads > 0
                          ? options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::vector<double> grid = FrequencyGrid(tf, options);
  result.omega_min = grid.front();
  result.omega_max = grid.back();
  result.points = static_cast<std::int64_t>(grid.size());
  result.stability = DecideFrequencyStability(params, input, output, options);
  const bool string_applies = output == FrequencyOutput::kGap && !tf.ring() &&
                              input.kind == FrequencyInput::Kind::kLeader && params.n >= 2;
  if (!string_applies) {
    result.string_stability_reason =
        output != FrequencyOutput::kGap ? "local string stability is defined for the gap output"
        : tf.ring() || input.kind != FrequencyInput::Kind::kLeader
            ? "local string stability is defined for the path driven by its leader "
              "(input leader)"
            : "local string stability needs N >= 2";
  }
  if (!result.stability.stable.value_or(false)) {
    result.reason = ReasonOf(result.stability);
    for (std::int64_t v : list) result.per_vehicle.push_back({v, std::nullopt, 0.0, 0.0});
    if (string_applies) result.string_stability_reason = result.reason;
    return result;
  }
  // Many vehicles: the grid is screened by one banded solve per frequency for all of them (in
  // blocks that bound the table's memory), then each vehicle is refined on its own.
  const std::size_t many = 8;
  const std::size_t block = std::max<std::size_t>(
      1, static_cast<std::size_t>(1e7) / std::max<std::size_t>(1, grid.size()));
  std::vector<cd> all;
  for (std::size_t first = 0; first < list.size(); first += block) {
    const std::size_t last = std::min(list.size(), first + block);
    std::vector<std::vector<double>> screened(last - first);
    if (list.size() > many) {
      for (auto& g : screened) g.resize(grid.size());
      for (std::size_t j = 0; j < grid.size(); ++j) {
        const bool ok = tf.EvaluateAll(cd(0.0, grid[j]), all);
        ++result.evaluations;
        for (std::size_t v = first; v < last; ++v) {
          screened[v - first][j] =
              ok ? std::log(std::abs(all[static_cast<std::size_t>(list[v] - tf.first_vehicle())]))
                 : tf.LogMagnitude(grid[j], list[v]);
        }
      }
    }
    for (std::size_t v = first; v < last; ++v) {
      result.per_vehicle.push_back(NormOf(tf, list[v], grid, std::move(screened[v - first]),
                                          result.stability.near_axis_poles, threads,
                                          &result.evaluations));
    }
  }

  if (string_applies) {
    result.local_string_stability = LocalStringStability(tf, grid, &result.evaluations);
  }
  return result;
}

// ---------------------------------------------------------------------------------------------
// Growth with N

HinfGrowth ComputeHinfGrowth(const PlatoonParams& params, const FrequencyInput& input,
                             FrequencyOutput output, const std::vector<std::int64_t>& ns,
                             const FrequencyOptions& options, const std::function<bool()>& stop) {
  options.Validate();
  if (ns.empty()) ThrowInvalid("n_list", "\"\"", "must list at least one N");
  for (std::int64_t n : ns) RequireAtLeast("n_list", n, 1);
  HinfGrowth growth;
  std::vector<double> log_n, n_values, log_norm;
  for (std::int64_t n : ns) {
    if (stop && stop()) {
      growth.stopped = true;
      growth.reason = "stopped";
      return growth;
    }
    PlatoonParams p = params;
    p.n = n;
    const HinfResult r = ComputeHinf(p, input, output, {n}, options);
    GrowthPoint point;
    point.n = n;
    const VehicleNorm& v = r.per_vehicle.front();
    if (r.reason.empty()) {
      point.hinf_norm = v.hinf_norm;
      point.log_hinf_norm = v.log_hinf_norm;
      point.peak_frequency = v.peak_frequency;
      if (std::isfinite(v.log_hinf_norm)) {
        log_n.push_back(std::log(static_cast<double>(n)));
        n_values.push_back(static_cast<double>(n));
        log_norm.push_back(v.log_hinf_norm);
      }
    } else {
      point.reason = r.reason;
      if (growth.reason.empty()) growth.reason = fmt::format("N = {}: {}", n, r.reason);
    }
    growth.points.push_back(point);
  }
  if (!growth.reason.empty()) return growth;
  if (log_n.size() < 3) {
    growth.reason = "the growth class needs at least three sizes with a finite norm";
    return growth;
  }
  const double n_lo = *std::min_element(n_values.begin(), n_values.end());
  const double n_hi = *std::max_element(n_values.begin(), n_values.end());
  if (n_hi < 2.0 * n_lo) {
    growth.reason = "the growth class needs sizes spanning a factor of at least 2 in N";
    return growth;
  }
  GrowthFit fit;
  std::tie(fit.exponent, fit.power_residual) = detail::FitLine(log_n, log_norm);
  std::tie(fit.rate, fit.exponential_residual) = detail::FitLine(n_values, log_norm);
  const auto at = [&](double n) {
    return log_norm[static_cast<std::size_t>(std::find(n_values.begin(), n_values.end(), n) -
                                             n_values.begin())];
  };
  const double excess = at(n_hi) - at(n_lo) - std::log(100.0 * n_hi / n_lo);
  if (fit.exponent < 0.1) {
    fit.growth_class = "bounded";
  } else if (fit.exponential_residual < fit.power_residual && excess > 0.0) {
    fit.growth_class = "exponential";
  } else {
    fit.growth_class = "polynomial";
  }
  growth.growth = fit;
  return growth;
}

}  // namespace platoon
