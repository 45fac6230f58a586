// Large platoons (active_window.h): the cost of a rational step per row of the full platoon,
// with the solves' passes fused (the default) against the same arithmetic in separate passes
// (the reference, bitwise the same result), next to the machine's memory bandwidth on a
// triad; and a leader step whose cost follows the window, not N.

#include <benchmark/benchmark.h>

#include <vector>

#include "platoon/simulation/simulator.h"

namespace {

// The full platoon for a fixed number of steps. Args: N, fused (1) or separate passes (0).
// ns_per_row: wall time per accepted step and vehicle (a step is 7 solves and 2 applications
// of M); bytes_per_row: what a step moves per vehicle by the count in bench_large's notes.
void BM_RationalFullStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  platoon::SolverOptions options;
  options.integrator = platoon::Integrator::kRational;
  options.active_window = false;
  options.fuse_passes = state.range(1) == 1;
  options.max_steps = 200;
  platoon::NullObserver null;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const auto r = platoon::Simulate(params, platoon::Scenario{}, 1e6, options, null);
    steps += r.stats.steps;
  }
  state.SetLabel(options.fuse_passes ? "fused" : "separate passes");
  state.counters["ns_per_row"] =
      benchmark::Counter(static_cast<double>(steps) * static_cast<double>(params.vehicles()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RationalFullStep)
    ->ArgsProduct({{1200, 100000, 1000000}, {1, 0}})
    ->Unit(benchmark::kMillisecond);

// a = b + s c over 3 x 8 MB, the STREAM triad: the bandwidth that the rows compete for.
void BM_Triad(benchmark::State& state) {
  const std::size_t n = 1 << 20;
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 0.5 * c[i];
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 3 * n * 8);
}
BENCHMARK(BM_Triad)->Unit(benchmark::kMillisecond);

// The paper's leader step for 1000 s, sampled every 10 s at vehicles 1 and 1000 (the issue's
// `simulate --t-end 1000 --dt 10 --vehicles 1,1000`): with the active window N = 10^6 costs
// about what N = 3000 does. Args: N, window (1) or full state (0).
void BM_LeaderStepWindow(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  platoon::SolverOptions options;
  options.active_window = state.range(1) == 1;
  double e1 = 0.0;
  for (auto _ : state) {
    platoon::Sampler sampler(params, platoon::Scenario{}, platoon::SampleTimes(1000.0, 10.0),
                             [&](const platoon::StateView& v) { e1 = v.e(1) + v.e(1000); });
    platoon::Simulate(params, platoon::Scenario{}, 1000.0, options, sampler);
  }
  benchmark::DoNotOptimize(e1);
  state.SetLabel(options.active_window ? "window" : "full state");
}
BENCHMARK(BM_LeaderStepWindow)
    ->Args({3000, 1})
    ->Args({100000, 1})
    ->Args({1000000, 1})
    ->Args({3000, 0})
    ->Args({100000, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
