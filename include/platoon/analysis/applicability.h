#pragma once
// Which analysis applies to which model, said once. Each analysis checks its rule at its public
// entry and throws std::invalid_argument with the reason when it does not apply (the CLI exits
// 2 with it); results that merely contain an inapplicable part (a prediction inside a
// transient report, a metric in a sweep) carry the reason instead of a number.

#include <string>

#include "platoon/model/platoon_params.h"

namespace platoon {

struct Applicability {
  bool applies = true;
  std::string reason;  // why not; empty when it applies
  explicit operator bool() const { return applies; }
  static Applicability Yes() { return {}; }
  static Applicability No(std::string why) { return {false, std::move(why)}; }
};

// Theorem stability-3rd-order (conditions I-III, margin, critical friction, admissible rho_v):
// the third-order vehicle and identical vehicles.
Applicability StabilityTheoremApplies(const PlatoonParams& params);

// The signal velocities c+- of eq. velc and everything built on them (the predictions of
// Theorem velocities-3rd-order and eq. totalErrEst, the wave analysis): the third-order
// vehicle, identical vehicles, a > 0 and real velocities (gv^2 beta_v^2 + 2 a gx >= 0, c+- not
// zero).
Applicability SignalVelocitiesApply(const PlatoonParams& params);

// The circular spectrum (eq. chareqNoPlug, one cubic per Fourier mode): circulant Laplacians,
// i.e. identical vehicles (the topology is ignored: it is always the ring's spectrum).
Applicability CircularSpectrumApplies(const PlatoonParams& params);

// The leader-step transient (half period, amplitudes, E): the path topology, whose leader is
// driven.
Applicability TransientApplies(const PlatoonParams& params);

// Throws std::invalid_argument("<analysis> does not apply: <reason>") unless `a` applies.
void RequireApplies(const Applicability& a, std::string_view analysis);

}  // namespace platoon
