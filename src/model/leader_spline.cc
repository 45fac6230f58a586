#include "platoon/model/leader_spline.h"

#include <algorithm>
#include <cstdint>

namespace platoon {

LeaderSpline::LeaderSpline(std::vector<PositionSample> samples) : samples_(std::move(samples)) {
  const std::size_t count = samples_.size();
  moments_.assign(count, 0.0);
  if (count < 3) return;
  // Thomas' algorithm on the interior moments: the system is strictly diagonally dominant
  // (2 (h_{k-1} + h_k) > h_{k-1} + h_k), so it needs no pivoting.
  const std::size_t interior = count - 2;
  std::vector<double> diag(interior), rhs(interior), upper(interior);
  for (std::size_t i = 0; i < interior; ++i) {
    const std::size_t k = i + 1;
    const double h0 = samples_[k].t - samples_[k - 1].t;
    const double h1 = samples_[k + 1].t - samples_[k].t;
    diag[i] = 2.0 * (h0 + h1);
    upper[i] = h1;
    rhs[i] = 6.0 * ((samples_[k + 1].x - samples_[k].x) / h1 - (samples_[k].x - samples_[k - 1].x) / h0);
    if (i > 0) {
      const double w = h0 / diag[i - 1];
      diag[i] -= w * upper[i - 1];
      rhs[i] -= w * rhs[i - 1];
    }
  }
  for (std::size_t i = interior; i-- > 0;) {
    const double next = i + 1 < interior ? moments_[i + 2] : 0.0;
    moments_[i + 1] = (rhs[i] - upper[i] * next) / diag[i];
  }
}

SplineState LeaderSpline::At(double t) const {
  if (empty()) return {};
  const PositionSample& first = samples_.front();
  const PositionSample& last = samples_.back();
  // The interval [t_k, t_{k+1}) that holds t, clamped to the first and the last.
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](double value, const PositionSample& s) { return value < s.t; });
  const std::size_t k =
      std::clamp<std::size_t>(static_cast<std::size_t>(after - samples_.begin()), 1, samples_.size() - 1) - 1;
  const PositionSample& lo = samples_[k];
  const PositionSample& hi = samples_[k + 1];
  const double h = hi.t - lo.t;
  const double m0 = moments_[k], m1 = moments_[k + 1];
  const double slope = (hi.x - lo.x) / h - h * (2.0 * m0 + m1) / 6.0;  // S'(t_k)
  const auto cubic = [&](double s) -> SplineState {
    const double jerk = (m1 - m0) / h;
    return {lo.x + s * (slope + s * (0.5 * m0 + s * jerk / 6.0)), slope + s * (m0 + 0.5 * s * jerk),
            m0 + s * jerk};
  };
  if (t < first.t) return {first.x + slope * (t - first.t), slope, 0.0};
  if (t >= last.t) {
    const double end_slope = cubic(h).v;  // S'(t_K)
    return {last.x + end_slope * (t - last.t), end_slope, 0.0};
  }
  return cubic(t - lo.t);
}

}  // namespace platoon
