// The rational method's accuracy policy (rational_integrator.h): where it applies, and where
// its rounding would be amplified beyond the tolerance (the steady offsets under the leader's
// acceleration, strongly non-normal paths with an unstable symbol).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "platoon/linalg/tridiagonal.h"
#include "platoon/model/coupling.h"
#include "platoon/model/symbol.h"
#include "platoon/simulation/rational_integrator.h"

namespace platoon {

bool RationalIntegratorApplies(const PlatoonParams& params, const Scenario& scenario) {
  // Its steps solve x' = A x + (the leader's piecewise-linear motion): no history for a delay
  // equation, no sinusoidal leader, no spline leader (its acceleration is not constant on a
  // segment).
  if (params.delayed() || scenario.sine_amplitude != 0.0 ||
      scenario.kind == ScenarioKind::kPositions) {
    return false;
  }
  for (const Disturbance& d : scenario.disturbances) {
    if (d.kind == DisturbanceKind::kSamples) return false;  // its forcing is not carried
  }
  // The family's other members (path only, without disturbances): the banded solves of
  // family_rational_stepper.h, pivoted, whatever the signs of the gains.
  if (!params.paper_member()) {
    return params.topology == Topology::kPath && scenario.disturbances.empty();
  }
  // The paper member's solves are scalar tridiagonal ones without pivoting.
  for (std::int64_t i = params.topology == Topology::kCircular ? 0 : 1; i <= params.n; ++i) {
    const VehicleParams v = params.Vehicle(i);
    if (!(v.friction >= 0 && v.gx >= 0 && v.gv >= 0)) return false;
  }
  return true;
}

double RationalSteadyOffset(const PlatoonParams& params, const Scenario& scenario) {
  params.Validate();
  scenario.Validate(params);
  // The offsets are the paper member's error frame's; the family's other members run in the
  // user's frame (family_rational_stepper.h).
  if (params.topology == Topology::kCircular || !params.paper_member() ||
      !RationalIntegratorApplies(params, scenario)) {
    return 0.0;
  }
  double max_a0 = 0.0;
  if (scenario.kind == ScenarioKind::kProfile) {
    for (const ProfilePoint& point : scenario.profile)
      max_a0 = std::max(max_a0, std::abs(scenario.Leader(point.t).a));
  }
  // Order 2: a constant force d_j (step, pulse) holds gx_j (Lx e_d)_j = -d_j, the same
  // amplification of a constant forcing from one vehicle (a sine's, at its amplitude, is
  // bounded alike at low frequency); the offsets of several add at most.
  const bool forces = params.order == 2 && !scenario.disturbances.empty();
  if (max_a0 == 0.0 && !forces) return 0.0;
  // e_p is linear in a0: (Lx e_p)_i = b_i / gx_i with b_i = a_i (order 3) or 1 (order 2).
  // Lx on the followers is an irreducibly diagonally dominant M-matrix, so Thomas needs no
  // pivoting; for rho_x > 1/2 its last pivot is about ((1 - rho_x) / rho_x)^N and may round
  // to zero, when the offsets are beyond 1 / eps.
  const Coupling coupling(params);
  const std::int64_t n = params.n;
  linalg::TridiagonalRows<double> rows;
  rows.Resize(n);
  coupling.AssembleRows(
      1, n,
      [](const CouplingRow&) {
        return Coupling::RowTerms{0.0, 1.0, 0.0};
      },
      rows.sub.data(), rows.diag.data(), rows.sup.data());
  linalg::ThomasLu<double> lu;
  if (!lu.Factor(rows.sub.data(), rows.diag.data(), rows.sup.data(), n)) return HUGE_VAL;
  std::vector<double> e(static_cast<std::size_t>(n));
  const auto largest = [&] {
    lu.Solve(e.data());
    double worst = 0.0;
    for (const double x : e) worst = std::max(worst, std::abs(x));
    return worst;
  };
  double offset = 0.0;
  if (max_a0 > 0.0) {
    for (std::int64_t i = 1; i <= n; ++i) {
      const CouplingRow r = coupling.row(i);
      e[static_cast<std::size_t>(i - 1)] = (params.order == 3 ? r.friction : 1.0) / r.gx;
    }
    offset += largest() * max_a0;
  }
  if (forces) {
    for (const Disturbance& d : scenario.disturbances) {
      std::fill(e.begin(), e.end(), 0.0);
      e[static_cast<std::size_t>(d.vehicle - 1)] = 1.0 / coupling.row(d.vehicle).gx;
      offset += largest() * std::abs(d.amplitude);
    }
  }
  return std::isfinite(offset) ? offset : HUGE_VAL;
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

double RationalFamilyNonNormality(const PlatoonParams& params) {
  params.Validate();
  bool one_way = true;
  for (std::int64_t i = 1; i < params.n; ++i) {
    const VehicleParams v = params.Vehicle(i);
    one_way &= v.rho_x == 0.0 && v.rho_v == 0.0;
  }
  if (one_way) return 0.0;
  PlatoonParams velocity = params;
  velocity.rho_x = params.rho_v;
  velocity.per_vehicle.rho_x = params.per_vehicle.rho_v;
  return std::max(RationalNonNormality(params), RationalNonNormality(velocity));
}

bool RationalIntegratorAccurate(const PlatoonParams& params, const Scenario& scenario,
                                const SolverOptions& options) {
  if (!params.paper_member()) return RationalFamilyNonNormality(params) <= kNonNormalDecades;
  if (RationalNonNormalUnstable(params)) return false;
  return kRationalOffsetRounding * RationalSteadyOffset(params, scenario) <= options.atol;
}

}  // namespace platoon
