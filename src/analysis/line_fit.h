#pragma once
// Internal to the analysis layer: the least-squares line used to classify growth with N (the
// flock probe's error, the H-infinity norm's growth).

#include <utility>
#include <vector>

namespace platoon::detail {

// Least squares y = c + slope x: slope and the sum of squared residuals.
inline std::pair<double, double> FitLine(const std::vector<double>& x,
                                         const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  const double slope = sxx > 0 ? sxy / sxx : 0.0;
  double ssr = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (my + slope * (x[i] - mx));
    ssr += r * r;
  }
  return {slope, ssr};
}

}  // namespace platoon::detail
