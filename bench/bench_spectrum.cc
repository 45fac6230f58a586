// The circular spectrum mode by mode (CircularMaxReal: one cubic per pair of conjugate modes,
// nothing stored). Counter "modes" is modes m = 1..N covered per second; the goal is
// N = 10^6 in well under a second.
// The path's rightmost pole in O(N) (EstimateRightmostRoot) against the dense path spectrum
// (ComputePathSpectrum, the O(N^3) reference) on the same platoon: goals N = 1200 in 0.1 s and
// N = 10^5 in 1 s for the whole `platoon stability`.

#include <benchmark/benchmark.h>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/rightmost_root.h"
#include "platoon/analysis/stability.h"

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

void BM_RightmostRoot(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  int counts = 0;
  for (auto _ : state) {
    const platoon::RightmostRoot r = platoon::EstimateRightmostRoot(params);
    counts = r.counts;
    benchmark::DoNotOptimize(r.real_part);
  }
  state.counters["counts"] = counts;
}

void BM_DensePathSpectrum(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(platoon::ComputePathSpectrum(params, params.n).max_real);
  }
}

BENCHMARK(BM_RightmostRoot)->Arg(250)->Arg(1200)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DensePathSpectrum)->Arg(250)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CircularMaxReal)->Arg(1000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CubicRoots);

}  // namespace
