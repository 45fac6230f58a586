// The C++ quickstart of docs/cpp.md: the paper's platoon of 100 followers, Theorem
// stability-3rd-order, the signal velocities c+- (eq. velc) and the leader step's transient,
// predicted (eqs. period, time, totalErrEst) against measured.
#include <cstdio>

#include "platoon/analysis/stability.h"
#include "platoon/analysis/transient.h"

int main() {
  platoon::PlatoonParams params;  // the paper's optimized platoon (Section 8)
  params.n = 100;
  const platoon::StabilityConditions stability = platoon::CheckStability(params);
  const platoon::TransientReport report = platoon::AnalyzeTransient(params, {});
  const platoon::TransientPrediction& predicted = *report.predicted;
  std::printf("stable %s, margin %.4f\n", stability.stable ? "yes" : "no", stability.margin);
  std::printf("c+ %.4f c- %.4f vehicles/s\n", predicted.c_plus, predicted.c_minus);
  std::printf("T predicted %.2f s, measured %.2f s\n", predicted.half_period,
              report.measured.half_period);
  std::printf("E predicted %.4g, measured %.4g m s\n", predicted.total_abs_error,
              report.measured.total_abs_error);
  return stability.stable && report.measured.converged ? 0 : 1;
}
