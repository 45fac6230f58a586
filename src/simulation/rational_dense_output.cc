// The rational method's dense output (rational_dense_output.h): on each step every component is
// the quintic Hermite interpolant of its value, first and second derivative at both ends.

#include <algorithm>
#include <array>
#include <cstdint>

#include "rational_dense_output.h"

namespace platoon::rational_detail {
namespace {

// Quintic Hermite basis on theta in [0, 1] for value, h * derivative and h^2 * second
// derivative at theta = 0 (first three) and theta = 1 (last three).
std::array<double, 6> HermiteBasis(double th) {
  const double t2 = th * th, t3 = t2 * th, t4 = t3 * th, t5 = t4 * th;
  return {1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5, th - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
          0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),  10.0 * t3 - 15.0 * t4 + 6.0 * t5,
          -4.0 * t3 + 7.0 * t4 - 3.0 * t5,        0.5 * (t3 - 2.0 * t4 + t5)};
}

}  // namespace

const std::vector<double>& RationalDenseStep::end_state() const {
  if (!end_written_) {
    end_.assign(y1_.data(), y1_.data() + y1_.size());
    FillFarField(window_, frame_.far, d_.t1, params_.order, end_.data());
    end_written_ = true;
  }
  return end_;
}

void RationalDenseStep::WindowPositionsAt(double t, double* z) const {
  // The derivatives of x are f's block 0 and, since M's first block row is [0 I 0],
  // the second derivatives are f's block 1.
  const std::int64_t m = dynamics_.vehicles();
  Interpolate(t, 0, d_.x0->data(), d_.f0->data(), d_.f0->data() + m, d_.x1->data(), d_.f1->data(),
              d_.f1->data() + m, z);
  if (!frame_.ring) z[0] = scenario_.Leader(t).z;
}

void RationalDenseStep::WindowStateAt(double t, double* y) const {
  const std::int64_t m = dynamics_.vehicles();
  if (!second_derivatives_) {
    // u'' = M u' + B C' + E d' (C' = (z_0', z_0'', 0) on a segment; d' = 0 but for a
    // sine); f's ghosts hold the far value C'.
    const VehicleRange rows = DynamicRows(window_, frame_.ring, params_.n);
    const std::int64_t top = dynamics_.top_block() * m;
    dynamics_.Apply(d_.f0->data(), d_.g0->data(), rows.first, rows.last, {d_.c0.v, d_.c0.a, 0.0},
                    false);
    dynamics_.AddForceRates(d_.g0->data() + top, rows.first, rows.last, 1.0, d_.t0);
    dynamics_.Apply(d_.f1->data(), d_.g1->data(), rows.first, rows.last, {d_.c1.v, d_.c1.a, 0.0},
                    false);
    dynamics_.AddForceRates(d_.g1->data() + top, rows.first, rows.last, 1.0, d_.t1);
    second_derivatives_ = true;
  }
  for (int b = 0; b < params_.order; ++b) {
    const std::int64_t o = b * m;
    Interpolate(t, b, d_.x0->data() + o, d_.f0->data() + o, d_.g0->data() + o, d_.x1->data() + o,
                d_.f1->data() + o, d_.g1->data() + o, y + o);
  }
  if (!frame_.ring) {
    const LeaderState leader = scenario_.Leader(t);
    y[0] = leader.z;
    y[m] = leader.v;
    if (params_.order == 3) y[2 * m] = d_.c0.a;
  }
}

void RationalDenseStep::Interpolate(double t, int b, const double* p0, const double* d0,
                                    const double* dd0, const double* p1, const double* d1,
                                    const double* dd1, double* out) const {
  const double h = d_.t1 - d_.t0;
  const double th = std::clamp((t - d_.t0) / h, 0.0, 1.0);
  const std::array<double, 6> w = HermiteBasis(th);
  const double w0 = w[0], w1 = w[1] * h, w2 = w[2] * h * h;
  const double w3 = w[3], w4 = w[4] * h, w5 = w[5] * h * h;
  const double offset = frame_.Offset(t, b);
  const double sign = frame_.Sign();
  for (const VehicleRange& r : window_.ranges()) {
    for (std::int64_t i = r.first; i <= r.last; ++i) {
      out[i] = offset + sign * (w0 * p0[i] + w1 * d0[i] + w2 * dd0[i] + w3 * p1[i] + w4 * d1[i] +
                                w5 * dd1[i]);
    }
  }
}

}  // namespace platoon::rational_detail
