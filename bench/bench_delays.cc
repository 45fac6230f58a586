// The delayed platoon in the time domain (issue 24, item 5): the leader step of the paper's
// platoon with a sensing delay of 0.1 s against the delay-free dopri5 run of the same platoon
// in the same binary. Target: within 5x. The ratio is the counter "ratio_to_delay_free" of the
// delayed case (the delay-free case runs first and leaves its time behind).
//   build/bench/platoon_bench_delays --benchmark_filter=BM_DelayedLeaderStep

#include <benchmark/benchmark.h>

#include <chrono>

#include "platoon/simulation/simulator.h"

namespace {

double delay_free_seconds = 0.0;

// Args: N, t_end, sensing delay in ms (0: the delay-free dopri5 run).
void BM_DelayedLeaderStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  params.sensing_delay = static_cast<double>(state.range(2)) * 1e-3;
  const double t_end = static_cast<double>(state.range(1));
  platoon::SolverOptions options;
  options.integrator = platoon::Integrator::kDopri5;
  platoon::NullObserver null;
  std::int64_t steps = 0, iterations = 0;
  double seconds = 0.0, history = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = platoon::Simulate(params, platoon::Scenario{}, t_end, options, null);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    steps += r.stats.steps;
    history = static_cast<double>(r.stats.history_bytes);
    ++iterations;
  }
  seconds /= static_cast<double>(iterations);
  if (state.range(2) == 0) delay_free_seconds = seconds;
  state.SetLabel(state.range(2) == 0 ? "delay-free dopri5" : "method of steps");
  state.counters["steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  state.counters["history_bytes"] = history;
  if (state.range(2) != 0 && delay_free_seconds > 0) {
    state.counters["ratio_to_delay_free"] = seconds / delay_free_seconds;
  }
}

BENCHMARK(BM_DelayedLeaderStep)
    ->Args({1200, 1000, 0})
    ->Args({1200, 1000, 100})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
