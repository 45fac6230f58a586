// Whole simulations through the library: accepted steps per second and the cost per vehicle
// and step, for the paper's leader step.

#include <benchmark/benchmark.h>

#include "platoon/simulator.h"

namespace {

void BM_LeaderStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  const double t_end = static_cast<double>(state.range(1));
  platoon::NullObserver null;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const auto r =
        platoon::Simulate(params, platoon::Scenario{}, t_end, platoon::SolverOptions{}, null);
    steps += r.stats.steps;
  }
  state.counters["steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  state.counters["ns_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(steps) * static_cast<double>(params.vehicles()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_LeaderStep)->Args({250, 1000})->Args({1200, 2000})->Unit(benchmark::kMillisecond);

}  // namespace
