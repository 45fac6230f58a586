#pragma once
// Internal to the simulation layer: the rational method's dense output, one accepted step as a
// DenseStep (rational_dense_output.cc), which the stepper hands to the driver.

#include <vector>

#include "platoon/common/zero_buffer.h"
#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/active_window.h"
#include "platoon/simulation/dense_output.h"
#include "rational_error_dynamics.h"

namespace platoon::rational_detail {

// The buffers of one accepted step, in the frame's coordinates: x and f = x' at both ends,
// x'' (computed on demand), and the user's end state.
struct StepData {
  double t0 = 0.0, t1 = 0.0;
  const ZeroBuffer* x0 = nullptr;
  const ZeroBuffer* f0 = nullptr;
  const ZeroBuffer* x1 = nullptr;
  const ZeroBuffer* f1 = nullptr;
  ZeroBuffer* g0 = nullptr;
  ZeroBuffer* g1 = nullptr;
  Clock c0, c1;  // the leader (path) at both ends
};

// One accepted step seen through DenseStep in the user's quantities.
class RationalDenseStep final : public DenseStep {
 public:
  RationalDenseStep(const ErrorDynamics& dynamics, const PlatoonParams& params,
                    const Scenario& scenario, const Frame& frame, const ActiveWindow& window,
                    const StepData& data, const ZeroBuffer& y1, std::vector<double>& end)
      : dynamics_(dynamics),
        params_(params),
        scenario_(scenario),
        frame_(frame),
        window_(window),
        d_(data),
        y1_(y1),
        end_(end) {}

  double t0() const override { return d_.t0; }
  double t1() const override { return d_.t1; }
  const ActiveWindow& window() const override { return window_; }
  FarField far_field() const override { return frame_.far; }
  int blocks() const override { return params_.order; }

  const double* window_end_state() const override { return y1_.data(); }
  // The full end state, written on demand (O(N)): the window's part and the far field.
  const std::vector<double>& end_state() const override;

  void WindowPositionsAt(double t, double* z) const override;
  void WindowStateAt(double t, double* y) const override;

 private:
  // Block b of the user's state at t on the window from the Hermite interpolant of x's value
  // (p), derivative (d) and second derivative (dd) at both ends.
  void Interpolate(double t, int b, const double* p0, const double* d0, const double* dd0,
                   const double* p1, const double* d1, const double* dd1, double* out) const;

  const ErrorDynamics& dynamics_;
  const PlatoonParams& params_;
  const Scenario& scenario_;  // the user's
  const Frame& frame_;
  const ActiveWindow& window_;
  StepData d_;
  const ZeroBuffer& y1_;
  std::vector<double>& end_;
  mutable bool second_derivatives_ = false;
  mutable bool end_written_ = false;
};

}  // namespace platoon::rational_detail
