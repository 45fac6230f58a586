#include "platoon/study/statistics.h"

#include <algorithm>
#include <cmath>

namespace platoon {

double Quantile(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

Distribution Summarize(const std::vector<double>& values) {
  std::vector<double> x;
  x.reserve(values.size());
  for (double v : values) {
    if (std::isfinite(v)) x.push_back(v);
  }
  Distribution d;
  d.count = static_cast<std::int64_t>(x.size());
  if (x.empty()) return d;
  std::sort(x.begin(), x.end());
  d.min = x.front();
  d.max = x.back();
  d.median = Quantile(x, 0.5);
  d.p95 = Quantile(x, 0.95);
  return d;
}

}  // namespace platoon
