// Uses the analysis and simulation layers of an installed platoon.
#include <cstdio>

#include "platoon/analysis/stability.h"
#include "platoon/simulation/simulator.h"

int main() {
  const platoon::PlatoonParams params;  // the paper's optimized platoon
  const platoon::StabilityConditions c = platoon::CheckStability(params);
  platoon::NullObserver observer;
  const platoon::SimulationResult r =
      platoon::Simulate(params, platoon::Scenario{}, 100.0, platoon::SolverOptions{}, observer);
  std::printf("critical_friction %.5f status %s\n", *c.critical_friction,
              std::string(platoon::StatusName(r.status)).c_str());
  return c.stable && r.status == platoon::SimulationStatus::kCompleted ? 0 : 1;
}
