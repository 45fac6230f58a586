#include "platoon/analysis/applicability.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace platoon {
namespace {

constexpr const char* kIdentical =
    "it assumes identical vehicles, and per-vehicle parameters differ from the scalars";

}  // namespace

Applicability StabilityTheoremApplies(const PlatoonParams& p) {
  if (p.order != 3) {
    return Applicability::No(fmt::format(
        "order = {}: Theorem stability-3rd-order is for the third-order vehicle (order 3)",
        p.order));
  }
  if (!p.identical()) return Applicability::No(kIdentical);
  return Applicability::Yes();
}

Applicability SignalVelocitiesApply(const PlatoonParams& p) {
  if (p.order != 3) {
    return Applicability::No(fmt::format(
        "order = {}: eq. velc is derived for the third-order vehicle (order 3)", p.order));
  }
  if (!p.identical()) return Applicability::No(kIdentical);
  if (!(p.friction > 0)) {
    return Applicability::No(
        fmt::format("friction = {}: eq. velc divides by the friction a, which must be > 0",
                    p.friction));
  }
  const double gb = p.gv * (1.0 - 2.0 * p.rho_v);
  const double disc = gb * gb + 2.0 * p.friction * p.gx;
  if (!(disc >= 0)) {
    return Applicability::No(fmt::format(
        "gv^2 (1 - 2 rho_v)^2 + 2 a gx = {} < 0: the signal velocities of eq. velc are not real",
        disc));
  }
  if (!(p.gx != 0)) {
    return Applicability::No("gx = 0: then c- = 0 and the half period of eq. period is infinite");
  }
  return Applicability::Yes();
}

Applicability CircularSpectrumApplies(const PlatoonParams& p) {
  if (!p.identical()) {
    return Applicability::No(
        "the Fourier modes diagonalize only circulant Laplacians, i.e. identical vehicles");
  }
  return Applicability::Yes();
}

Applicability TransientApplies(const PlatoonParams& p) {
  if (p.topology != Topology::kPath) {
    return Applicability::No(
        "topology = \"circular\": the leader step needs a driven leader (topology \"path\")");
  }
  return Applicability::Yes();
}

void RequireApplies(const Applicability& a, std::string_view analysis) {
  if (!a) throw std::invalid_argument(fmt::format("{} does not apply: {}", analysis, a.reason));
}

}  // namespace platoon
