#pragma once
// Closed-form wave quantities of the paper's asymptotic analysis (Sections 5-7).

#include "platoon/analysis/applicability.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

struct WaveSpeeds {
  double beta_v = 0.0;  // 1 - 2 rho_v
  // eq. velc: c± = (gv beta_v ± sqrt(gv^2 beta_v^2 + 2 a gx)) / (2 a)  [vehicles/s]
  double c_plus = 0.0;
  double c_minus = 0.0;
};

// Throws std::invalid_argument with the reason where SignalVelocitiesApply() says no.
WaveSpeeds SignalVelocities(const PlatoonParams& params);

// eq. jhat: Jhat = 2 a sqrt(1/gx^2 + 2a / (gv^2 beta_v^2 gx)); +inf when beta_v = 0.
double Jhat(const PlatoonParams& params);

// The predictions of Theorem velocities-3rd-order and eq. totalErrEst for the leader step.
struct TransientPrediction {
  double c_plus = 0.0;
  double c_minus = 0.0;
  double first_amplitude = 0.0;  // eq. time: A_1 = N / |c+|
  double amplitude_ratio = 0.0;  // eq. amplDecay: A_{k+1}/A_k = |c-| / |c+|
  double half_period = 0.0;      // eq. period: T = N (1/|c+| + 1/|c-|)
  double jhat = 0.0;             // eq. jhat
  double total_abs_error = 0.0;  // eq. totalErrEst: E = Jhat/12 N (N+1) (4N-1)
};

// Throws std::invalid_argument with the reason where SignalVelocitiesApply() says no.
TransientPrediction PredictTransient(const PlatoonParams& params);

}  // namespace platoon
