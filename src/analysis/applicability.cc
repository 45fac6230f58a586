#include "platoon/analysis/applicability.h"

#include <algorithm>

#include "platoon/common/validation.h"

namespace platoon {
namespace {

Applicability NotIdentical() {
  return Applicability::No("per_vehicle", "(per-vehicle parameters)",
                           "it assumes identical vehicles, and some vehicle's parameters differ "
                           "from the scalars");
}

// The paper's analyses are for identical vehicles coupled to their nearest neighbours only.
Applicability PaperModel(const PlatoonParams& p) {
  if (Applicability member = PaperMemberApplies(p); !member) return member;
  if (p.leader_coupling != 0) {
    return Applicability::No("leader_coupling", FormatNumber(p.leader_coupling),
                             "the paper's analysis is for nearest-neighbour coupling "
                             "(leader_coupling = 0)");
  }
  if (!p.identical()) return NotIdentical();
  return Applicability::Yes();
}

}  // namespace

Applicability PaperMemberApplies(const PlatoonParams& p) {
  if (p.paper_member()) return Applicability::Yes();
  const std::string rule =
      "the paper's analysis is for its member of the model family (plant paper, headway 0, "
      "look-ahead 1 with weight 1, no feedforward)";
  if (p.plant != Plant::kPaper) {
    std::string quoted(1, '"');
    quoted.append(PlantName(p.plant)).push_back('"');
    return Applicability::No("plant", quoted, rule);
  }
  if (p.headway != 0) return Applicability::No("headway", FormatNumber(p.headway), rule);
  if (p.feedforward) return Applicability::No("feedforward", "true", rule);
  if (const PlatoonParams::DelayRef d = p.first_delay(); !d.field.empty()) {
    return Applicability::No(std::string(d.field), FormatNumber(d.value),
                             "the paper's analysis is for its member of the model family without "
                             "delays");
  }
  if (p.look_ahead != 1) return Applicability::No("look_ahead", std::to_string(p.look_ahead), rule);
  return Applicability::No("look_ahead_weights", FormatNumber(p.look_ahead_weights.at(0)), rule);
}

Applicability StabilityTheoremApplies(const PlatoonParams& p) {
  if (p.order != 3) {
    return Applicability::No("order", std::to_string(p.order),
                             "it is for the third-order vehicle (order 3)");
  }
  return PaperModel(p);
}

Applicability SignalVelocitiesApply(const PlatoonParams& p) {
  if (p.order != 3) {
    return Applicability::No("order", std::to_string(p.order),
                             "eq. velc is derived for the third-order vehicle (order 3)");
  }
  if (const Applicability model = PaperModel(p); !model) return model;
  if (!(p.friction > 0)) {
    return Applicability::No("friction", FormatNumber(p.friction),
                             "eq. velc divides by the friction a, which must be > 0");
  }
  const double gb = p.gv * (1.0 - 2.0 * p.rho_v);
  const double disc = gb * gb + 2.0 * p.friction * p.gx;
  if (!(disc >= 0)) {
    return Applicability::No("gx", FormatNumber(p.gx),
                             "gv^2 (1 - 2 rho_v)^2 + 2 a gx = " + FormatNumber(disc) +
                                 " < 0: the signal velocities of eq. velc are not real");
  }
  if (!(p.gx != 0)) {
    return Applicability::No("gx", "0",
                             "then c- = 0 and the half period of eq. period is infinite");
  }
  return Applicability::Yes();
}

Applicability CircularSpectrumApplies(const PlatoonParams& p) {
  if (Applicability member = PaperMemberApplies(p); !member) return member;
  if (p.leader_coupling != 0) return PaperModel(p);
  if (!p.identical()) {
    return Applicability::No(
        "per_vehicle", "(per-vehicle parameters)",
        "the Fourier modes diagonalize only circulant Laplacians, i.e. identical vehicles");
  }
  return Applicability::Yes();
}

namespace {
double MaxSensingDelay(const PlatoonParams& p) {
  double s = p.per_vehicle.sensing_delay.empty() ? p.sensing_delay : 0.0;
  for (double x : p.per_vehicle.sensing_delay) s = std::max(s, x);
  return s;
}
}  // namespace

Applicability TransientApplies(const PlatoonParams& p) {
  if (p.topology != Topology::kPath) {
    return Applicability::No("topology", "\"circular\"",
                             "the leader step needs a driven leader (topology \"path\")");
  }
  // e_i = z_0 - z_i measures the distance to the leader against the standstill spacing; with a
  // time headway the equilibrium behind a moving leader has e_i = i h v, so E grows without
  // bound and T (the first zero of e_N) and A_k lose their meaning. Without a headway every
  // member of the family settles to e_i = 0 and is measured as the paper's platoon.
  if (p.headway != 0) {
    return Applicability::No(
        "headway", FormatNumber(p.headway),
        "the transient's error e_i = z_0 - z_i settles to i h v behind the moving leader, so "
        "its T, A_k and E = sum_i integral |e_i| dt are defined for headway = 0 only");
  }
  // A sensing delay makes each follower measure its predecessor where it was theta_s ago: behind
  // a leader moving at v the measured gap is short by v theta_s, so the equilibrium has
  // e_i != 0 growing along the platoon (x_{i-1} - x_i - d = v theta_s at the tail). The
  // communication and actuation delays leave the equilibrium e_i = 0.
  if (const double s = MaxSensingDelay(p); s > 0) {
    return Applicability::No(
        "sensing_delay", FormatNumber(s),
        "behind the moving leader the delayed measurement x_{i-1}(t - theta_s) settles the gaps "
        "at d + v theta_s, so e_i = z_0 - z_i does not tend to 0 and T, A_k and E are not "
        "defined (communication and actuation delays keep e_i -> 0)");
  }
  return Applicability::Yes();
}

Applicability FamilyFrequencyApplies(const PlatoonParams& p) {
  if (p.topology != Topology::kPath) {
    return Applicability::No("topology", "\"circular\"",
                             "the family's transfer functions are those of the path (a leader "
                             "input)");
  }
  return Applicability::Yes();
}

void RequireApplies(const Applicability& a, std::string_view analysis) {
  if (!a) ThrowInvalid(a.field, a.value, std::string(analysis) + " does not apply: " + a.rule);
}

}  // namespace platoon
