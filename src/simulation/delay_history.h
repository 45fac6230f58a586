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
// the five coefficients of component k at c[5 k .. 5 k + 4] (one cache line per read).
struct HistoryStep {
  double t0 = 0.0, t1 = 0.0;
  std::vector<double> c;
};

inline double Interpolate(const double* c, double theta) {
  return c[0] + theta * (c[1] + (1.0 - theta) * (c[2] + theta * (c[3] + (1.0 - theta) * c[4])));
}

class DelayHistory {
 public:
  void Reset(std::size_t size, double keep) {
    size_ = size;
    keep_ = keep;
    steps_.clear();
    peak_ = 0;
  }
  // A buffer for the next step's coefficients (recycled from pruned steps).
  HistoryStep TakeBuffer() {
    HistoryStep s;
    if (!spare_.empty()) {
      s = std::move(spare_.back());
      spare_.pop_back();
    }
    s.c.resize(5 * size_);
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
