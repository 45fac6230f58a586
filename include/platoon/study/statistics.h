#pragma once
// The distribution of a metric over the points of a sweep (a Monte Carlo over seeds, for
// example): count, min, median, 95th percentile, max.

#include <cstdint>
#include <vector>

namespace platoon {

// The p-quantile (0 <= p <= 1) of `sorted` (ascending, not empty) by linear interpolation
// between the order statistics (Hyndman and Fan's type 7, the default of R and numpy):
// with h = (n - 1) p, x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)).
double Quantile(const std::vector<double>& sorted, double p);

struct Distribution {
  std::int64_t count = 0;  // the values that exist (NaN cells, not applicable or not computed,
                           // are left out)
  double min = 0.0, median = 0.0, p95 = 0.0, max = 0.0;  // meaningful when count > 0
};

// Of the finite values of `values` (NaN and infinities are left out).
Distribution Summarize(const std::vector<double>& values);

}  // namespace platoon
