#include "platoon/analysis/frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/common/validation.h"
#include "platoon/linalg/tridiagonal.h"
#include "scaled_complex.h"
#include "transfer_rows.h"

namespace platoon {

// The shared helpers (scaled_complex.h, transfer_rows.h), as if declared here.
using namespace frequency_detail;

// ---------------------------------------------------------------------------------------------
// Rows of P(s) and the pole bound

TransferFunction::Rows frequency_detail::AssembleTransferRows(const Coupling& coupling) {
  TransferFunction::Rows out;
  const std::int64_t n = coupling.n();
  const std::size_t rows = static_cast<std::size_t>(coupling.ring() ? n + 1 : n);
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
      out.kx_sub, out.kx_diag, out.kx_sup);
  assemble(
      [](const CouplingRow& r) {
        return Coupling::RowTerms{0.0, 0.0, r.gv};
      },
      out.kv_sub, out.kv_diag, out.kv_sup);
  assemble(
      [](const CouplingRow& r) {
        return Coupling::RowTerms{r.friction, 0.0, 0.0};
      },
      unused_sub, out.friction, unused_sup);
  // The leader's weights gx_i W and gv_i W of every follower row (path only): they add to the
  // row sums, and with the leader input they are the right-hand side's entries beyond row 1.
  out.leader_coupled = coupling.leader_coupling() != 0.0;
  if (out.leader_coupled) {
    out.kx_leader.resize(rows);
    out.kv_leader.resize(rows);
    for (std::int64_t i = 1; i <= n; ++i) {
      const CouplingRow r = coupling.row(i);
      out.kx_leader[static_cast<std::size_t>(i - 1)] = r.gx * r.x.leader;
      out.kv_leader[static_cast<std::size_t>(i - 1)] = r.gv * r.v.leader;
    }
  }
  return out;
}

// For |s| > R, ||s^-order (P(s) - s^order I)||_inf <= alpha / |s| + beta / |s|^2 + gamma / |s|^3
// < 1 (order 3; order 2 without the friction), so P(s) is nonsingular.
double frequency_detail::PoleBoundOf(const TransferFunction::Rows& rows, int order) {
  double fa = 0.0, fb = 0.0, fc = 0.0;
  for (std::size_t k = 0; k < rows.friction.size(); ++k) {
    fa = std::max(fa, std::abs(rows.friction[k]));
    fb = std::max(fb, std::abs(rows.kv_sub[k]) + std::abs(rows.kv_diag[k]) +
                          std::abs(rows.kv_sup[k]));
    fc = std::max(fc, std::abs(rows.kx_sub[k]) + std::abs(rows.kx_diag[k]) +
                          std::abs(rows.kx_sup[k]));
  }
  const double bound = order == 3 ? std::max({3.0 * fa, std::sqrt(3.0 * fb), std::cbrt(3.0 * fc)})
                                  : std::max(2.0 * fb, std::sqrt(2.0 * fc));
  return std::max(bound * 1.001, 1e-6);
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
  uniform_ = coupling_.uniform();
  const std::size_t rows = static_cast<std::size_t>(ring_ ? n + 1 : n);
  rows_ = AssembleTransferRows(coupling_);
  pole_bound_ = PoleBoundOf(rows_, order_);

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

}  // namespace platoon
