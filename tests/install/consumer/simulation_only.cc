// Links platoon::simulation alone.
#include <cstdio>

#include "platoon/simulation/simulator.h"

int main() {
  platoon::PlatoonParams params;
  params.n = 10;
  platoon::NullObserver observer;
  const platoon::SimulationResult r =
      platoon::Simulate(params, platoon::Scenario{}, 50.0, platoon::SolverOptions{}, observer);
  std::printf("steps %lld\n", static_cast<long long>(r.stats.steps));
  return r.status == platoon::SimulationStatus::kCompleted ? 0 : 1;
}
