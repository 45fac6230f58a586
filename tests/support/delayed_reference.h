#pragma once
// The delayed platoon's linear delay equation x'(t) = sum_k A_k x(t - tau_k), built here from the
// equations of issue 24 (the delays added to the model family's, model/family.h), independently
// of the library's FamilyModel: the followers' states only (the leader's terms are inputs),
// vehicle i (1..N) at stride (i - 1) + k with k = 0: x, 1: v, 2: c (paper) or al (lag), 3: U
// (feedforward). Order 3 only.
//   sensing theta_s:  g_ik = x_{i-k}(t - theta_s) - x_i - k h v_i,
//                     r_ik = v_{i-k}(t - theta_s) - v_i - k h acc_i,
//                     g'_i = x_i - x_{i+1}(t - theta_s) - h v_{i+1}(t - theta_s),
//                     r'_i = v_i - v_{i+1}(t - theta_s) - h acc_{i+1}(t - theta_s);
//   communication:    h U_i' = -U_i + fb_i + U_{i-1}(t - theta_c);
//   actuation phi:    c_i' = U_i(t - phi) (paper), tau_i al_i' = -al_i + U_i(t - phi) (lag),
// with U_i = fb_i without feedforward (the standstill gaps d drop out of the linear part).

#include <Eigen/Dense>

#include <algorithm>
#include <complex>
#include <map>

#include "platoon/model/platoon_params.h"

namespace platoon::testing {

class DelayedReference {
 public:
  explicit DelayedReference(const PlatoonParams& p)
      : stride_(3 + (p.feedforward ? 1 : 0)), size_(stride_ * p.n) {
    const std::int64_t n = p.n;
    const double h = p.headway;
    for (std::int64_t i = 1; i <= n; ++i) {
      const VehicleParams v = p.Vehicle(i);
      const double ts = v.sensing_delay;
      // Another vehicle's quantities at t - theta_s; the leader's (j = 0) are inputs.
      const auto X = [&](std::int64_t j) { return Unit(j, 0, j == i ? 0.0 : ts); };
      const auto V = [&](std::int64_t j) { return Unit(j, 1, j == i ? 0.0 : ts); };
      const auto Acc = [&](std::int64_t j) {
        const double d = j == i ? 0.0 : ts;
        if (p.plant == Plant::kLag) return Unit(j, 2, d);
        return Add(Scale(Unit(j, 1, d), -p.Vehicle(j).friction), Unit(j, 2, d));
      };
      const auto g = [&](std::int64_t k) {
        return Add(Add(X(i - k), Scale(X(i), -1.0)), Scale(V(i), -k * h));
      };
      const auto r = [&](std::int64_t k) {
        return Add(Add(V(i - k), Scale(V(i), -1.0)), Scale(Acc(i), -k * h));
      };
      const double cx = i < n ? 1.0 - v.rho_x : 1.0, cv = i < n ? 1.0 - v.rho_v : 1.0;
      Form fb;
      for (std::int64_t k = 1; k <= std::min<std::int64_t>(p.look_ahead, i); ++k) {
        const double w = p.look_ahead_weights.empty() ? 1.0 : p.look_ahead_weights[k - 1];
        fb = Add(fb, Add(Scale(g(k), w * v.gx * cx), Scale(r(k), w * v.gv * cv)));
      }
      if (i < n) {
        const Form rear_g = Add(Add(X(i), Scale(X(i + 1), -1.0)), Scale(V(i + 1), -h));
        const Form rear_r = Add(Add(V(i), Scale(V(i + 1), -1.0)), Scale(Acc(i + 1), -h));
        fb = Add(fb, Add(Scale(rear_g, -v.gx * v.rho_x), Scale(rear_r, -v.gv * v.rho_v)));
      }
      fb = Add(fb, Add(Scale(g(i), p.leader_coupling * v.gx), Scale(r(i), p.leader_coupling * v.gv)));
      Form u = fb;
      if (p.feedforward) {
        Form ff = Add(Scale(Unit(i, 3, 0.0), -1.0), fb);
        if (i >= 2) ff = Add(ff, Unit(i - 1, 3, v.comm_delay));
        Set(i, 3, Scale(ff, 1.0 / h));
        u = Unit(i, 3, 0.0);
      }
      const Form late = Shift(u, v.actuation_delay);
      Set(i, 0, Unit(i, 1, 0.0));
      if (p.plant == Plant::kLag) {
        Set(i, 1, Unit(i, 2, 0.0));
        Set(i, 2, Scale(Add(Scale(Unit(i, 2, 0.0), -1.0), late), 1.0 / v.tau));
      } else {
        Set(i, 1, Add(Scale(Unit(i, 1, 0.0), -v.friction), Unit(i, 2, 0.0)));
        Set(i, 2, late);
      }
    }
  }

  // tau -> A_tau.
  const std::map<double, Eigen::MatrixXd>& terms() const { return a_; }
  Eigen::Index size() const { return size_; }
  // The characteristic matrix s I - sum_k A_k e^{-s tau_k}.
  Eigen::MatrixXcd Characteristic(std::complex<double> s) const {
    Eigen::MatrixXcd m = s * Eigen::MatrixXcd::Identity(size_, size_);
    for (const auto& [tau, a] : a_) m -= std::exp(-s * tau) * a.cast<std::complex<double>>();
    return m;
  }

 private:
  using Form = std::map<double, Eigen::RowVectorXd>;  // delay -> coefficients
  Form Unit(std::int64_t j, int k, double delay) const {
    Form f;
    if (j == 0) return f;  // the leader: an input
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(size_);
    r(stride_ * (j - 1) + k) = 1.0;
    f[delay] = r;
    return f;
  }
  static Form Add(Form a, const Form& b) {
    for (const auto& [d, r] : b) {
      auto it = a.find(d);
      if (it == a.end()) {
        a[d] = r;
      } else {
        it->second += r;
      }
    }
    return a;
  }
  static Form Scale(Form a, double c) {
    for (auto& [d, r] : a) r *= c;
    return a;
  }
  static Form Shift(const Form& a, double delay) {
    Form out;
    for (const auto& [d, r] : a) out = Add(out, Form{{d + delay, r}});
    return out;
  }
  void Set(std::int64_t i, int k, const Form& f) {
    for (const auto& [d, r] : f) {
      auto it = a_.find(d);
      if (it == a_.end()) it = a_.emplace(d, Eigen::MatrixXd::Zero(size_, size_)).first;
      it->second.row(stride_ * (i - 1) + k) += r;
    }
  }

  int stride_;
  Eigen::Index size_;
  std::map<double, Eigen::MatrixXd> a_;
};

}  // namespace platoon::testing
