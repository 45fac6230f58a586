// The O(N) right-hand side kernel (PlatoonRhs::Evaluate). Counter "vehicle_updates" is
// vehicles updated per second; the goal is >= 1e9 on one core.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "platoon/simulation/platoon_rhs.h"

namespace {

void BM_Rhs(benchmark::State& state, platoon::Topology topology, int order) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  params.topology = topology;
  params.order = order;
  platoon::Scenario scenario;
  const platoon::PlatoonRhs rhs(params, scenario);
  std::vector<double> y(params.state_size()), f(y.size());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& v : y) v = u(rng);
  double t = 0.0;
  for (auto _ : state) {
    rhs.Evaluate(y.data(), f.data(), t);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
    t += 1e-9;
  }
  state.counters["vehicle_updates"] = benchmark::Counter(
      static_cast<double>(params.vehicles()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_Rhs, path_order3, platoon::Topology::kPath, 3)
    ->Arg(100)
    ->Arg(1200)
    ->Arg(10000)
    ->Arg(100000);
BENCHMARK_CAPTURE(BM_Rhs, circular_order3, platoon::Topology::kCircular, 3)->Arg(1200);
BENCHMARK_CAPTURE(BM_Rhs, path_order2, platoon::Topology::kPath, 2)->Arg(1200);

}  // namespace
