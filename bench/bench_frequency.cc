// One transfer-function evaluation of the paper's path platoon (a = 2, gx = 6.2, gv = 10,
// rho = (0.5, 0.4)) from the leader to the positions, at s = 0.01 j:
//  - AllVehicles: G_1..G_N by one banded LU solve (Coupling::Assemble, PivotedTridiagonalLu);
//  - LastVehicle: G_N alone by the structured continuant sweeps, four frequencies per sweep
//    (the H-infinity search's kernel); time per frequency.
// Counter "rows" is matrix rows (times frequencies) processed per second.

#include <benchmark/benchmark.h>

#include <complex>
#include <vector>

#include "platoon/analysis/frequency.h"

namespace {

platoon::PlatoonParams Paper(std::int64_t n) {
  platoon::PlatoonParams p;
  p.n = n;
  return p;
}

void BM_TransferAllVehicles(benchmark::State& state) {
  const platoon::TransferFunction tf(Paper(state.range(0)), {},
                                     platoon::FrequencyOutput::kPosition);
  std::vector<std::complex<double>> out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tf.EvaluateAll({0.0, 0.01}, out));
    benchmark::ClobberMemory();
  }
  state.counters["rows"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

void BM_TransferLastVehicle(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  const platoon::TransferFunction tf(Paper(n), {}, platoon::FrequencyOutput::kPosition);
  const double omega[4] = {0.01, 0.011, 0.012, 0.013};
  double out[4];
  for (auto _ : state) {
    tf.LogMagnitudes(omega, 4, n, out);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(4 * state.iterations());  // frequencies
  state.counters["rows"] =
      benchmark::Counter(4.0 * static_cast<double>(n) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

BENCHMARK(BM_TransferAllVehicles)->Arg(1200)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TransferLastVehicle)->Arg(1200)->Arg(100000)->Unit(benchmark::kMicrosecond);

}  // namespace
