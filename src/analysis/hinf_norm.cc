#include "platoon/analysis/frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "brent_search.h"
#include "local_string_stability.h"
#include "platoon/common/validation.h"
#include "scaled_complex.h"

namespace platoon {

// The shared helpers (scaled_complex.h, brent_search.h, local_string_stability.h), as if
// declared here.
using namespace frequency_detail;

// ---------------------------------------------------------------------------------------------
// H-infinity norms

std::vector<double> FrequencyGrid(const TransferFunction& tf, const FrequencyOptions& options) {
  options.Validate();
  double lo = options.omega_min, hi = options.omega_max;
  std::int64_t points = options.points;
  if (points == 0) {
    const TransferFunction::Rows& rows = tf.rows();
    double gx_min = kInf, a_max = 0.0;
    for (std::size_t k = 0; k < rows.kx_diag.size(); ++k) {
      if (rows.kx_diag[k] > 0) gx_min = std::min(gx_min, rows.kx_diag[k]);
      a_max = std::max(a_max, rows.friction[k]);
    }
    if (!std::isfinite(gx_min)) gx_min = 1.0;
    const double scale =
        tf.params().order == 3 && a_max > 0 ? std::sqrt(gx_min / a_max) : std::sqrt(gx_min);
    const double lowest = kPi / (2.0 * static_cast<double>(tf.params().n)) * scale;
    lo = 0.01 * lowest;
    hi = 4.0 * tf.PoleBound();
    if (!(hi > lo)) hi = 1e4 * lo;
    points = static_cast<std::int64_t>(std::ceil(250.0 * std::log10(hi / lo))) + 1;
  }
  std::vector<double> grid(static_cast<std::size_t>(points));
  const double a = std::log(lo), b = std::log(hi);
  for (std::int64_t i = 0; i < points; ++i) {
    grid[static_cast<std::size_t>(i)] =
        i == points - 1
            ? hi
            : std::exp(a + (b - a) * static_cast<double>(i) / static_cast<double>(points - 1));
  }
  grid[0] = lo;
  return grid;
}

namespace {

// The automatic grid's density, which resolves the peaks that matter (frequency.h).
constexpr double kSearchPointsPerDecade = 250.0;

// `grid` with every interval cut into log-spaced pieces no wider than the automatic grid's
// (kSearchPointsPerDecade), its own points kept. A given grid is the Bode table's and may be
// coarse, but Brent's method refines a local maximum only inside its two grid intervals, and a
// coarse interval holds many local maxima (the path's modes lie about 1 / N apart): searched on
// the given points alone, `--omega 1e-3:1e3:7` reports 2.386 for N = 250, whose norm is 2.645.
std::vector<double> Subdivided(const std::vector<double>& grid) {
  std::vector<double> fine;
  fine.reserve(grid.size());
  for (std::size_t j = 0; j + 1 < grid.size(); ++j) {
    const double a = grid[j], ratio = grid[j + 1] / grid[j];
    // The tolerance keeps an interval that is already one step wide (up to rounding) whole.
    const double pieces =
        std::max(1.0, std::ceil(kSearchPointsPerDecade * std::log10(ratio) - 1e-6));
    fine.push_back(a);
    for (double k = 1.0; k < pieces; k += 1.0) fine.push_back(a * std::pow(ratio, k / pieces));
  }
  if (!grid.empty()) fine.push_back(grid.back());
  return fine;
}

// The largest of the sampled ln|h| (values g on grid) after refining every local maximum
// inside its two grid intervals; `log_at(omegas, values)` evaluates ln|h| at a batch of
// frequencies. Local maxima within rounding noise of both neighbours (1e-12 in ln) are plateaus
// and are not refined. The objective is |h|^-2 relative to the sampled peak, which is quadratic
// in omega next to a lightly damped pole, so that Brent's parabolic steps converge at once.
// With `polish`, `log_at` is a faster approximation used for the whole search (the closed form
// of a platoon of polish_size vehicles); the peaks close to the largest are then polished with
// `exact_at` in windows of +-20 estimated widths, and only exact values are reported.
template <class LogAt, class ExactAt>
Peak RefineMaxima(const std::vector<double>& grid, const std::vector<double>& g,
                  const std::vector<StabilityVerdict::NearAxisPole>& poles, LogAt&& log_at,
                  ExactAt&& exact_at, bool polish, std::int64_t polish_size,
                  std::int64_t* evaluations) {
  Peak best;
  const std::size_t n = g.size();
  double sampled = -kInf;
  std::size_t arg = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (g[j] > sampled) sampled = g[j], arg = j;
  }
  double spacing = 0.0;  // the largest relative grid spacing
  for (std::size_t j = 1; j < n; ++j) spacing = std::max(spacing, grid[j] / grid[j - 1] - 1.0);
  const double margin = std::log(100.0 * std::sqrt(1.0 + std::pow(spacing / 2e-3, 2)));
  // The grid samples may come from a cheaper screening (a banded solve for all vehicles): the
  // local maxima (and the largest sample) are evaluated with log_at before their searches
  // start.
  std::vector<std::size_t> centres_j;
  for (std::size_t j = 0; j < n; ++j) {
    const double left = j > 0 ? g[j - 1] : -kInf;
    const double right = j + 1 < n ? g[j + 1] : -kInf;
    const bool maximum = g[j] >= left && g[j] >= right && g[j] - std::min(left, right) >= 1e-12 &&
                         std::isfinite(g[j]);
    // Which local maxima can matter: a peak of a pole with damping sigma >= 1e-3 omega (the
    // closer ones have their own windows below) is sampled within half a grid spacing d of its
    // top, at no less than 1 / sqrt(1 + (d / 2 sigma)^2) of its height. A local maximum more
    // than 100 times that factor below the largest sample cannot hold the supremum.
    if ((maximum && g[j] >= sampled - margin) || j == arg) centres_j.push_back(j);
  }
  std::vector<double> at(centres_j.size()), exact(centres_j.size());
  for (std::size_t c = 0; c < centres_j.size(); ++c) at[c] = grid[centres_j[c]];
  if (!at.empty()) log_at(at, exact);
  *evaluations += static_cast<std::int64_t>(at.size());
  std::vector<BrentSearch> searches;
  std::vector<double> refs;
  for (std::size_t c = 0; c < centres_j.size(); ++c) {
    const std::size_t j = centres_j[c];
    if (!polish && exact[c] > best.log_value) best = {exact[c], grid[j]};
    if (!std::isfinite(exact[c])) continue;
    searches.emplace_back(grid[j > 0 ? j - 1 : 0], grid[j + 1 < n ? j + 1 : n - 1], grid[j], 1.0,
                          1e-11, 1e-300);
    refs.push_back(exact[c]);
  }
  // Windows of +-20 dampings around the near-axis poles inside the grid's range, from their
  // centres (evaluated first).
  std::vector<double> centres, centre_values;
  for (const StabilityVerdict::NearAxisPole& pole : poles) {
    if (pole.omega > grid.front() && pole.omega < grid.back()) centres.push_back(pole.omega);
  }
  centre_values.resize(centres.size());
  if (!centres.empty()) log_at(centres, centre_values);
  *evaluations += static_cast<std::int64_t>(centres.size());
  for (std::size_t i = 0, c = 0; i < poles.size(); ++i) {
    const StabilityVerdict::NearAxisPole& pole = poles[i];
    if (!(pole.omega > grid.front() && pole.omega < grid.back())) continue;
    const double value = centre_values[c++];
    if (!std::isfinite(value)) continue;
    if (!polish && value > best.log_value) best = {value, pole.omega};
    const double half = 20.0 * pole.damping;
    searches.emplace_back(std::max(pole.omega - half, 0.5 * pole.omega), pole.omega + half,
                          pole.omega, 1.0, 1e-11, 1e-300);
    refs.push_back(value);
  }
  const auto run = [&](std::vector<BrentSearch>& list, const std::vector<double>& ref, auto&& at) {
    std::vector<double> omegas, values;
    std::vector<std::size_t> active;
    for (;;) {
      omegas.clear();
      active.clear();
      for (std::size_t i = 0; i < list.size(); ++i) {
        if (list[i].done()) continue;
        active.push_back(i);
        omegas.push_back(list[i].proposal());
      }
      if (active.empty()) break;
      values.resize(omegas.size());
      at(omegas, values);
      *evaluations += static_cast<std::int64_t>(omegas.size());
      for (std::size_t k = 0; k < active.size(); ++k) {
        list[active[k]].Feed(std::exp(-2.0 * (values[k] - ref[active[k]])));
      }
    }
  };
  run(searches, refs, log_at);
  if (!polish) {
    for (std::size_t i = 0; i < searches.size(); ++i) {
      const double value = refs[i] - 0.5 * std::log(searches[i].fx());
      if (value > best.log_value) best = {value, searches[i].x()};
    }
    return best;
  }
  double top = -kInf;
  std::vector<double> found(searches.size());
  for (std::size_t i = 0; i < searches.size(); ++i) {
    found[i] = refs[i] - 0.5 * std::log(searches[i].fx());
    top = std::max(top, found[i]);
  }
  std::vector<BrentSearch> polishing;
  std::vector<double> starts, exact_refs;
  // The closed form's relative error next to a resonance grows like N eps |G| (~1e-6 at N =
  // 10^5): every peak that close to the top is polished.
  const double n_f = static_cast<double>(polish_size);
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < searches.size(); ++i) {
    if (found[i] >= top - (1e-4 + 1e-13 * n_f * n_f)) chosen.push_back(i);
  }
  for (std::size_t i : chosen) starts.push_back(searches[i].x());
  exact_refs.resize(starts.size());
  if (!starts.empty()) exact_at(starts, exact_refs);
  *evaluations += static_cast<std::int64_t>(starts.size());
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const BrentSearch& s = searches[chosen[c]];
    const double x = s.x(), curvature = s.curvature();
    // f = (|G(x)| / |G|)^2 ~ 1 + ((omega - x) / width)^2 next to the peak.
    const double width = curvature > 0 ? std::sqrt(2.0 * s.fx() / curvature) : 1e-3 * x;
    const double half = std::max(20.0 * width, 1e-9 * x);
    if (exact_refs[c] > best.log_value) best = {exact_refs[c], x};
    polishing.emplace_back(std::max(grid.front(), x - half), std::min(grid.back(), x + half), x,
                           1.0, 1e-11, 1e-300);
  }
  run(polishing, exact_refs, exact_at);
  for (std::size_t c = 0; c < polishing.size(); ++c) {
    const double value = exact_refs[c] - 0.5 * std::log(polishing[c].fx());
    if (value > best.log_value) best = {value, polishing[c].x()};
  }
  return best;
}

// ln |G| of `vehicle` at count frequencies, split over up to `threads` threads in contiguous
// chunks of whole lane groups. Every value is computed exactly as on one thread, so the result
// does not depend on the thread count. Small jobs stay on the calling thread.
void ParallelLogMagnitudes(const TransferFunction& tf, std::int64_t vehicle, const double* omega,
                           std::int64_t count, double* out, int threads) {
  const double work = static_cast<double>(count) * static_cast<double>(tf.last_vehicle());
  const std::int64_t groups = (count + 3) / 4;
  const int t = static_cast<int>(std::min<std::int64_t>(threads, groups));
  if (t <= 1 || work < 2e5) {
    tf.LogMagnitudes(omega, count, vehicle, out);
    return;
  }
  std::vector<std::thread> pool;
  for (int k = 0; k < t; ++k) {
    const std::int64_t first = std::min(count, groups * k / t * 4);
    const std::int64_t last = std::min(count, groups * (k + 1) / t * 4);
    if (first >= last) continue;
    pool.emplace_back(
        [&, first, last] { tf.LogMagnitudes(omega + first, last - first, vehicle, out + first); });
  }
  for (std::thread& th : pool) th.join();
}

// `screened`: ln |G| of the vehicle on the grid from a banded solve for all vehicles (many
// vehicles asked), else empty and computed here.
VehicleNorm NormOf(const TransferFunction& tf, std::int64_t vehicle,
                   const std::vector<double>& grid, std::vector<double> screened,
                   const std::vector<StabilityVerdict::NearAxisPole>& poles, int threads,
                   std::int64_t* evaluations, const std::function<bool()>& stop) {
  std::vector<double> g = std::move(screened);
  const bool closed = tf.uniform() && !tf.ring() && vehicle == tf.last_vehicle() &&
                      tf.input().kind == FrequencyInput::Kind::kLeader && tf.last_vehicle() >= 2 &&
                      !tf.rows().leader_coupled;
  // In chunks of about 4e6 vehicle-frequencies (milliseconds), `stop` polled before each; a
  // chunk is a multiple of 4 frequencies (whole lane groups), so the values do not change.
  const std::int64_t chunk = std::max<std::int64_t>(
      4, static_cast<std::int64_t>(4e6 / static_cast<double>(tf.last_vehicle())) / 4 * 4);
  const auto exact = [&](const std::vector<double>& w, std::vector<double>& out) {
    const auto count = static_cast<std::int64_t>(w.size());
    for (std::int64_t first = 0; first < count; first += chunk) {
      PollStop(stop);
      ParallelLogMagnitudes(tf, vehicle, w.data() + first, std::min(chunk, count - first),
                            out.data() + first, threads);
    }
  };
  const auto screen = [&](const std::vector<double>& w, std::vector<double>& out) {
    PollStop(stop);
    tf.ScreenLogMagnitudes(w.data(), static_cast<std::int64_t>(w.size()), vehicle, out.data());
  };
  if (g.empty()) {
    g.resize(grid.size());
    if (closed) {
      screen(grid, g);
    } else {
      exact(grid, g);
    }
    *evaluations += static_cast<std::int64_t>(grid.size());
  }
  // Identical vehicles, last vehicle: the whole search runs on the O(1) closed form, and the
  // peaks it finds are polished exactly.
  Peak best =
      closed ? RefineMaxima(grid, g, poles, screen, exact, true, tf.last_vehicle(), evaluations)
             : RefineMaxima(grid, g, poles, exact, exact, false, 0, evaluations);
  const double at_zero = std::log(std::abs(tf.Evaluate(cd(0.0, 0.0), vehicle)));
  ++*evaluations;
  if (at_zero > best.log_value) best = {at_zero, 0.0};
  const double at_inf = std::log(std::abs(tf.HighFrequencyLimit(vehicle)));
  if (at_inf >= best.log_value) best = {at_inf, kInf};
  VehicleNorm norm;
  norm.vehicle = vehicle;
  norm.log_hinf_norm = best.log_value;
  norm.peak_frequency = best.omega;
  if (best.log_value < 709.0) norm.hinf_norm = std::exp(best.log_value);
  return norm;
}

std::string ReasonOf(const StabilityVerdict& v) {
  if (!v.stable.has_value()) return "stability undecided: " + v.reason;
  return "not stable: " + v.reason;
}

// The norms of `list` and, where it applies, the local string stability, into `result`
// (whose stability verdict says stable). Throws StopRequested when `stop` says stop.
void SearchNorms(const TransferFunction& tf, const std::vector<std::int64_t>& list,
                 const std::vector<double>& grid, int threads, const std::function<bool()>& stop,
                 HinfResult& result) {
  // Many vehicles: the grid is screened by one banded solve per frequency for all of them (in
  // blocks that bound the table's memory), then each vehicle is refined on its own.
  const std::size_t many = 8;
  const std::size_t block = std::max<std::size_t>(
      1, static_cast<std::size_t>(1e7) / std::max<std::size_t>(1, grid.size()));
  std::vector<cd> all;
  for (std::size_t first = 0; first < list.size(); first += block) {
    const std::size_t last = std::min(list.size(), first + block);
    std::vector<std::vector<double>> screened(last - first);
    if (list.size() > many) {
      for (auto& g : screened) g.resize(grid.size());
      for (std::size_t j = 0; j < grid.size(); ++j) {
        PollStop(stop);
        const bool ok = tf.EvaluateAll(cd(0.0, grid[j]), all);
        ++result.evaluations;
        for (std::size_t v = first; v < last; ++v) {
          screened[v - first][j] =
              ok ? std::log(std::abs(all[static_cast<std::size_t>(list[v] - tf.first_vehicle())]))
                 : tf.LogMagnitude(grid[j], list[v]);
        }
      }
    }
    for (std::size_t v = first; v < last; ++v) {
      result.per_vehicle.push_back(NormOf(tf, list[v], grid, std::move(screened[v - first]),
                                          result.stability.near_axis_poles, threads,
                                          &result.evaluations, stop));
    }
  }

  if (result.string_stability_reason.empty()) {
    result.local_string_stability = LocalStringStability(tf, grid, &result.evaluations, stop);
  }
}

}  // namespace

HinfResult ComputeHinf(const PlatoonParams& params, const FrequencyInput& input,
                       FrequencyOutput output, const std::vector<std::int64_t>& vehicles,
                       const FrequencyOptions& options, const std::function<bool()>& stop) {
  options.Validate();
  const TransferFunction tf(params, input, output);
  std::vector<std::int64_t> list =
      vehicles.empty() ? std::vector<std::int64_t>{params.n} : vehicles;
  for (std::int64_t v : list) {
    if (v < tf.first_vehicle() || v > tf.last_vehicle()) {
      ThrowInvalid("vehicles", fmt::format("{}", v),
                   fmt::format("must be in {}..{}", tf.first_vehicle(), tf.last_vehicle()));
    }
  }
  HinfResult result;
  const int threads = options.threads > 0
                          ? options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  result.stability = DecideFrequencyStability(params, input, output, options);
  std::vector<double> grid = FrequencyGrid(tf, options);
  // The automatic grid starts two decades below the path's lowest mode at rho_x = 1/2; poles
  // far slower than that (rho_x > 1/2: a pair at about sqrt(gx lambda_min / a), lambda_min ~
  // ((1 - rho_x) / rho_x)^N) have their peak below it. It then starts two decades below the
  // verdict's first turn, at the same density.
  const double turn = result.stability.first_turn;
  if (options.points == 0 && turn > 0.0 && turn < 10.0 * grid.front()) {
    FrequencyOptions extended = options;
    extended.omega_min = 0.01 * turn;
    extended.omega_max = grid.back();
    extended.points =
        static_cast<std::int64_t>(std::ceil(250.0 * std::log10(grid.back() / (0.01 * turn)))) + 1;
    grid = FrequencyGrid(tf, extended);
  }
  if (options.points != 0) grid = Subdivided(grid);
  result.omega_min = grid.front();
  result.omega_max = grid.back();
  result.points = static_cast<std::int64_t>(grid.size());
  const bool string_applies = output == FrequencyOutput::kGap && !tf.ring() &&
                              input.kind == FrequencyInput::Kind::kLeader && params.n >= 2;
  if (!string_applies) {
    result.string_stability_reason =
        output != FrequencyOutput::kGap ? "local string stability is defined for the gap output"
        : tf.ring() || input.kind != FrequencyInput::Kind::kLeader
            ? "local string stability is defined for the path driven by its leader "
              "(input leader)"
            : "local string stability needs N >= 2";
  }
  if (!result.stability.stable.value_or(false)) {
    result.reason = ReasonOf(result.stability);
    for (std::int64_t v : list) result.per_vehicle.push_back({v, std::nullopt, 0.0, 0.0});
    if (string_applies) result.string_stability_reason = result.reason;
    return result;
  }
  try {
    SearchNorms(tf, list, grid, threads, stop, result);
  } catch (const StopRequested&) {
    result.per_vehicle.clear();
    result.local_string_stability.reset();
    result.stopped = true;
  }
  return result;
}

}  // namespace platoon
