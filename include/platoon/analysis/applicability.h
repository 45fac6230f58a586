#pragma once
// Which analysis applies to which model, said once. Each analysis checks its rule at its public
// entry and throws std::invalid_argument with the reason when it does not apply (the CLI exits
// 2 with it); results that merely contain an inapplicable part (a prediction inside a
// transient report, a metric in a sweep) carry the reason instead of a number.

#include <string>
#include <string_view>
#include <utility>

#include "platoon/model/platoon_params.h"

namespace platoon {

struct Applicability {
  bool applies = true;
  // Why not: the input that rules it out (field and value as the user gave them) and the rule.
  std::string field, value, rule;
  // "<field> = <value>: <rule>"; empty when it applies.
  std::string reason() const {
    return applies ? std::string() : field + " = " + value + ": " + rule;
  }
  explicit operator bool() const { return applies; }
  static Applicability Yes() { return {}; }
  static Applicability No(std::string field, std::string value, std::string rule) {
    return {false, std::move(field), std::move(value), std::move(rule)};
  }
};

// Theorem stability-3rd-order (conditions I-III, margin, critical friction, admissible rho_v):
// the third-order vehicle, identical vehicles, no leader coupling.
Applicability StabilityTheoremApplies(const PlatoonParams& params);

// The signal velocities c+- of eq. velc and everything built on them (the predictions of
// Theorem velocities-3rd-order and eq. totalErrEst, the wave analysis): the third-order
// vehicle, identical vehicles, no leader coupling, a > 0 and real velocities (gv^2 beta_v^2 + 2 a
// gx >= 0, c+- not zero).
Applicability SignalVelocitiesApply(const PlatoonParams& params);

// The circular spectrum (eq. chareqNoPlug, one cubic per Fourier mode): circulant Laplacians,
// i.e. identical vehicles (the topology is ignored: it is always the ring's spectrum).
Applicability CircularSpectrumApplies(const PlatoonParams& params);

// Every analysis above is the paper member's (PlatoonParams::paper_member()): any other member
// of the model family (model/family.h) gets No with the first family field that differs.

// The leader-step transient (half period, amplitudes, E): the path topology, whose leader is
// driven, and no time headway (with one, e_i = z_0 - z_i does not settle to 0). Its
// measurement applies to every other member of the model family; its predictions
// (SignalVelocitiesApply) to the paper's member alone.
Applicability TransientApplies(const PlatoonParams& params);

// The paper's member of the model family (PlatoonParams::paper_member()); otherwise No naming
// the first family field that differs from it.
Applicability PaperMemberApplies(const PlatoonParams& params);

// The family's frequency analysis (analysis/family_frequency.h): the path topology.
Applicability FamilyFrequencyApplies(const PlatoonParams& params);

// Unless `a` applies, throws std::invalid_argument
// "<field> = <value> is invalid: <analysis> does not apply: <rule>".
void RequireApplies(const Applicability& a, std::string_view analysis);

}  // namespace platoon
