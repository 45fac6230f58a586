// A CACC platoon (Ploeg et al. 2011) of 20 cars braking, through an installed platoon:
// the gap errors of cars 1, 10 and 20 every 5 s, and the string-stability verdict.
#include <cstdio>

#include "platoon/analysis/family_frequency.h"
#include "platoon/model/presets.h"
#include "platoon/simulation/trajectory.h"

int main() {
  platoon::PlatoonParams cacc;
  platoon::ApplyPreset(platoon::Preset::kPloegCacc, cacc);  // lag plant, h = 0.5 s, feedforward
  cacc.n = 20;
  platoon::Scenario braking;
  braking.kind = platoon::ScenarioKind::kProfile;
  braking.profile = {{0.0, 25.0}, {5.0, 25.0}, {10.0, 10.0}};  // 25 m/s, then 3 m/s^2 braking
  const platoon::Trajectory run =
      platoon::SimulateTrajectory(cacc, braking, platoon::SampleTimes(30.0, 5.0));
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    std::printf("t = %4.1f s  gap errors", run.t[k]);
    for (const std::int64_t i : {1, 10, 20}) {  // g_i1 = x_{i-1} - x_i - h v_i (d = 0)
      const double gap = run.position(k, i - 1) - run.position(k, i) - cacc.headway * run.velocity(k, i);
      std::printf("  %+.4f", gap);
    }
    std::printf("\n");
  }
  const platoon::FamilyFrequency f = platoon::ComputeFamilyFrequency(cacc);
  std::printf("string stable: %s (sup |Gamma| = %.6f)\n", *f.string_stable ? "yes" : "no",
              f.worst.value);
  return *f.string_stable ? 0 : 1;
}
