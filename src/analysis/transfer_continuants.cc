#include "platoon/analysis/frequency.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "scaled_complex.h"
#include "transfer_rows.h"

namespace platoon {

// The shared helpers (scaled_complex.h, transfer_rows.h), as if declared here.
using namespace frequency_detail;

// ---------------------------------------------------------------------------------------------
// Transfer functions on the path: continuant recurrences (the banded solves, the ring's mode
// sum and the construction are in transfer_function.cc)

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

}  // namespace platoon
