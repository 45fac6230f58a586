// The circular spectrum mode by mode (CircularMaxReal: one cubic per pair of conjugate modes,
// nothing stored). Counter "modes" is modes m = 1..N covered per second; the goal is
// N = 10^6 in well under a second.

#include <benchmark/benchmark.h>

#include "platoon/analysis/circular_spectrum.h"

namespace {

void BM_CircularMaxReal(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(platoon::CircularMaxReal(params));
  }
  state.counters["modes"] =
      benchmark::Counter(static_cast<double>(params.n) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_CubicRoots(benchmark::State& state) {
  const double phi = 0.01;
  const auto lv = platoon::LaplacianEigenvalue(10.0, 0.4, phi);
  const auto lx = platoon::LaplacianEigenvalue(6.2, 0.5, phi);
  for (auto _ : state) {
    benchmark::DoNotOptimize(platoon::CubicRoots(2.0, lv, lx));
  }
}

BENCHMARK(BM_CircularMaxReal)->Arg(1000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CubicRoots);

}  // namespace
