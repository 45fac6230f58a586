#pragma once
// Internal to the H-infinity search of the analysis layer (hinf_norm.cc,
// local_string_stability.cc): Brent's minimizer, one proposal at a time, and the peak that a
// search reports.

#include <algorithm>
#include <cmath>

#include "scaled_complex.h"

namespace platoon::frequency_detail {

// Brent's minimization (R. P. Brent, Algorithms for Minimization without Derivatives, 1973,
// ch. 5: golden section with parabolic interpolation) of f on [a, b] from the interior or end
// point x with known fx, to |x - x*| <= rel |x| + abs_tol. Written as a state machine that
// proposes one point at a time, so that many searches can share batched evaluations.
class BrentSearch {
 public:
  BrentSearch(double a, double b, double x, double fx, double rel, double abs_tol)
      : a_(a), b_(b), x_(x), w_(x), v_(x), fx_(fx), fw_(fx), fv_(fx), rel_(rel), abs_(abs_tol) {
    Next();
  }
  bool done() const { return done_; }
  double proposal() const { return u_; }
  double x() const { return x_; }
  double fx() const { return fx_; }
  // f'' from the parabola through the last three distinct points (0 when unknown).
  double curvature() const {
    if (x_ == w_ || x_ == v_ || w_ == v_) return 0.0;
    return 2.0 * ((fv_ - fx_) / (v_ - x_) - (fw_ - fx_) / (w_ - x_)) / (v_ - w_);
  }

  void Feed(double fu) {
    const double u = u_;
    if (fu <= fx_) {
      (u < x_ ? b_ : a_) = x_;
      v_ = w_;
      fv_ = fw_;
      w_ = x_;
      fw_ = fx_;
      x_ = u;
      fx_ = fu;
    } else {
      (u < x_ ? a_ : b_) = u;
      if (fu <= fw_ || w_ == x_) {
        v_ = w_;
        fv_ = fw_;
        w_ = u;
        fw_ = fu;
      } else if (fu <= fv_ || v_ == x_ || v_ == w_) {
        v_ = u;
        fv_ = fu;
      }
    }
    Next();
  }

 private:
  void Next() {
    static constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
    const double m = 0.5 * (a_ + b_);
    double tol = rel_ * std::abs(x_) + abs_;
    // Where the parabola through x, w, v shows the curvature f'' of the minimum, locating x to
    // h changes f by f'' h^2 / 2: a value tolerance of 1e-10 f needs only h = sqrt(2e-10 f /
    // f''), which for broad peaks is far above the frequency tolerance.
    const double c = curvature();
    if (c > 0 && fx_ > 0) tol = std::max(tol, std::sqrt(2e-10 * fx_ / c));
    const double t2 = 2.0 * tol;
    if (std::abs(x_ - m) <= t2 - 0.5 * (b_ - a_) || ++iterations_ > 200) {
      done_ = true;
      return;
    }
    double p = 0.0, q = 0.0, r = 0.0;
    if (std::abs(e_) > tol) {
      r = (x_ - w_) * (fx_ - fv_);
      q = (x_ - v_) * (fx_ - fw_);
      p = (x_ - v_) * q - (x_ - w_) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      r = e_;
      e_ = d_;
    }
    if (std::abs(p) < std::abs(0.5 * q * r) && p > q * (a_ - x_) && p < q * (b_ - x_)) {
      d_ = p / q;  // parabolic step
      const double u = x_ + d_;
      if (u - a_ < t2 || b_ - u < t2) d_ = x_ < m ? tol : -tol;
    } else {
      e_ = (x_ < m ? b_ : a_) - x_;  // golden section step
      d_ = kGolden * e_;
    }
    u_ = x_ + (std::abs(d_) >= tol ? d_ : (d_ > 0.0 ? tol : -tol));
  }

  double a_, b_, x_, w_, v_, fx_, fw_, fv_;
  double rel_, abs_;
  double d_ = 0.0, e_ = 0.0, u_ = 0.0;
  int iterations_ = 0;
  bool done_ = false;
};

struct Peak {
  double log_value = -kInf;
  double omega = 0.0;
};

}  // namespace platoon::frequency_detail
