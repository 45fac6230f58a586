#include "local_string_stability.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "brent_search.h"
#include "platoon/analysis/frequency.h"
#include "scaled_complex.h"

namespace platoon::frequency_detail {

// ||G_k / G_{k-1}||_inf for k = 2..N (see ComputeHinf). One backward sweep gives every ratio at
// one frequency, so the search shares sweeps between vehicles: the grid, then 16 log-spaced
// points inside the two grid intervals of every local maximum of any ratio (the ratios of the
// interior vehicles are nearly the same function, so their maxima share brackets), and
// finally Brent's method on the eight largest peaks.
StringStability LocalStringStability(const TransferFunction& tf, const std::vector<double>& grid,
                                     std::int64_t* evaluations,
                                     const std::function<bool()>& stop) {
  const std::size_t count = static_cast<std::size_t>(tf.last_vehicle() - 1);
  const std::size_t points = grid.size();
  std::vector<Peak> peaks(count);
  std::vector<char> bracket(points, 0);
  std::vector<double> prev(count, -kInf), cur, next;
  const auto note = [&](const std::vector<double>& values, double omega) {
    for (std::size_t k = 0; k < count; ++k) {
      if (values[k] > peaks[k].log_value) peaks[k] = {values[k], omega};
    }
  };
  for (std::size_t j = 0; j <= points; ++j) {
    if (j < points) {
      PollStop(stop);
      tf.GapRatioLogs(grid[j], next);
      ++*evaluations;
      note(next, grid[j]);
    } else {
      next.assign(count, -kInf);
    }
    if (j >= 1) {
      for (std::size_t k = 0; k < count && !bracket[j - 1]; ++k) {
        if (cur[k] >= prev[k] && cur[k] >= next[k] && cur[k] - std::min(prev[k], next[k]) > 1e-12) {
          bracket[j - 1] = 1;
        }
      }
      prev.swap(cur);
    }
    cur.swap(next);
  }
  constexpr int kSub = 16;
  std::vector<double> values;
  for (std::size_t j = 0; j < points; ++j) {
    if (!bracket[j]) continue;
    const double a = std::log(grid[j > 0 ? j - 1 : 0]);
    const double b = std::log(grid[std::min(j + 1, points - 1)]);
    for (int i = 1; i <= kSub; ++i) {
      const double omega = std::exp(a + (b - a) * i / (kSub + 1.0));
      PollStop(stop);
      tf.GapRatioLogs(omega, values);
      ++*evaluations;
      note(values, omega);
    }
  }
  // The sub-grid spacing in ln omega (at most), the half width of the final brackets.
  const double spacing = 2.0 * (std::log(grid.back()) - std::log(grid.front())) /
                         static_cast<double>(std::max<std::size_t>(points - 1, 1)) / (kSub + 1.0);
  std::vector<std::size_t> order(count);
  for (std::size_t k = 0; k < count; ++k) order[k] = k;
  const std::size_t top = std::min<std::size_t>(8, count);
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(top), order.end(),
                    [&](std::size_t x, std::size_t y) {
                      return peaks[x].log_value > peaks[y].log_value ||
                             (peaks[x].log_value == peaks[y].log_value && x < y);
                    });
  for (std::size_t t = 0; t < top; ++t) {
    const std::size_t k = order[t];
    const std::int64_t vehicle = static_cast<std::int64_t>(k) + 2;
    const double center = peaks[k].omega, ref = peaks[k].log_value;
    if (!std::isfinite(ref)) continue;
    const double lo = std::max(grid.front(), center * std::exp(-spacing));
    const double hi = std::min(grid.back(), center * std::exp(spacing));
    BrentSearch search(lo, hi, center, 1.0, 1e-11, 1e-300);
    while (!search.done()) {
      PollStop(stop);
      ++*evaluations;
      search.Feed(std::exp(-2.0 * (tf.GapRatioLog(search.proposal(), vehicle) - ref)));
    }
    const double value = ref - 0.5 * std::log(search.fx());
    if (value > peaks[k].log_value) peaks[k] = {value, search.x()};
  }
  std::size_t worst = 0;
  for (std::size_t k = 1; k < count; ++k) {
    if (peaks[k].log_value > peaks[worst].log_value) worst = k;
  }
  StringStability s;
  s.worst_vehicle = static_cast<std::int64_t>(worst) + 2;
  s.worst_value = std::exp(peaks[worst].log_value);
  s.worst_frequency = peaks[worst].omega;
  s.stable = s.worst_value <= 1.0;
  return s;
}

}  // namespace platoon::frequency_detail
