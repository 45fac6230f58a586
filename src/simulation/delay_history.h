#pragma once
// The history of a delayed run (delay_integrator.h): the continuous extension of each accepted
// step kept while it reaches back to t - tau_max, and its values at any earlier time.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

namespace platoon::delay_detail {

// Dormand-Prince's continuous extension on [t0, t1], theta = (s - t0) / (t1 - t0):
//   y(theta) = r1 + theta (r2 + (1 - theta) (r3 + theta (r4 + (1 - theta) r5))),
// coefficient j of component k at c[j n + k] for a state of size n: an evaluation interpolates
// runs of consecutive components, five contiguous streams that the compiler vectorizes.
struct HistoryStep {
  double t0 = 0.0, t1 = 0.0;
  std::vector<double> c;
};

// out[k] = y_k(theta) for k in [begin, end).
inline void InterpolateRun(const double* c, std::size_t n, double theta, std::size_t begin,
                           std::size_t end, double* out) {
  const double* __restrict c0 = c;
  const double* __restrict c1 = c + n;
  const double* __restrict c2 = c + 2 * n;
  const double* __restrict c3 = c + 3 * n;
  const double* __restrict c4 = c + 4 * n;
  double* __restrict o = out;
  const double u = 1.0 - theta;
  for (std::size_t k = begin; k < end; ++k) {
    o[k] = c0[k] + theta * (c1[k] + u * (c2[k] + theta * (c3[k] + u * c4[k])));
  }
}

class DelayHistory {
 public:
  void Reset(std::size_t size, double keep) {
    size_ = size;
    keep_ = keep;
    steps_.clear();
    peak_ = 0;
  }
  // A buffer for the next step's coefficients: recycled from a pruned step, else a copy of
  // `blank` (5 size values; the stepper writes only its active window into it).
  HistoryStep TakeBuffer(const std::vector<double>& blank) {
    HistoryStep s;
    if (!spare_.empty()) {
      s = std::move(spare_.back());
      spare_.pop_back();
    } else {
      s.c = blank;
    }
    return s;
  }
  // Appends an accepted step and drops the steps that end before t1 - keep.
  void Push(HistoryStep step) {
    const double horizon = step.t1 - keep_;
    steps_.push_back(std::move(step));
    while (steps_.size() > 1 && steps_.front().t1 < horizon) {
      spare_.push_back(std::move(steps_.front()));
      steps_.pop_front();
    }
    peak_ = std::max(peak_, steps_.size());
  }
  bool empty() const { return steps_.empty(); }
  const HistoryStep& back() const { return steps_.back(); }

  // The step that holds s and its theta. `left`: the step with t0 < s <= t1 (the left limit at
  // a step boundary, where a jump may sit), else t0 <= s < t1. Beyond the last step's end
  // (rounding of t + h - tau) the last step at theta slightly above 1.
  struct Point {
    const double* c = nullptr;
    double theta = 0.0;
  };
  Point Locate(double s, bool left) const {
    std::size_t lo = 0, hi = steps_.size();  // first step whose t0 is past s
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      const bool past = left ? steps_[mid].t0 >= s : steps_[mid].t0 > s;
      if (past) {
        hi = mid;
      } else {
        lo = mid + 1;
      }
    }
    const HistoryStep& step = steps_[lo == 0 ? 0 : lo - 1];
    return {step.c.data(), (s - step.t0) / (step.t1 - step.t0)};
  }

  // Peak bytes of the coefficients kept.
  std::int64_t peak_bytes() const {
    return static_cast<std::int64_t>(peak_ * 5 * size_ * sizeof(double));
  }
  std::int64_t peak_steps() const { return static_cast<std::int64_t>(peak_); }

 private:
  std::size_t size_ = 0;
  double keep_ = 0.0;
  std::deque<HistoryStep> steps_;
  std::vector<HistoryStep> spare_;
  std::size_t peak_ = 0;
};

}  // namespace platoon::delay_detail
