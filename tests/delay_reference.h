#pragma once
// The delayed model family built in the test from issue 24's equations, independently of the
// library's FamilyModel: the linear delay equation
//   x'(t) = A_0 x(t) + sum_k A_k x(t - theta_k) + sum_k B_k u(t - theta_k),
// u = (z_0, z_0', z_0'') the leader's position, velocity and acceleration, with the state
// (z_i, v_i, a_i[, U_i]) per follower i = 1..N (z_i = x_i + i d: the standstill gaps absorbed),
// a_i the vehicle's own acceleration (-a v + c for the paper plant, al for the lag plant).
// Equations (issue 24, "Definitions"), vehicle i with theta_s, theta_c, phi its own delays:
//   g_ik = z_{i-k}(t - theta_s) - z_i - k h v_i,      r_ik = v_{i-k}(t - theta_s) - v_i - k h a_i
//   g'_i = z_i - z_{i+1}(t - theta_s) - h v_{i+1}(t - theta_s)
//   r'_i = v_i - v_{i+1}(t - theta_s) - h a_{i+1}(t - theta_s)
//   fb_i = sum_k w_k (gx c_x g_ik + gv c_v r_ik) - [i < N](gx rho_x g'_i + gv rho_v r'_i)
//          + W (gx g_ii + gv r_ii)
//   feedforward: h U_i' = -U_i + fb_i + F_{i-1}(t - theta_c), F_j = U_j, F_0 = z_0''
//   plant input U_i(t - phi) (U_i = fb_i without feedforward):
//     paper a_i' = -a_i friction + U_i(t - phi);  lag tau a_i' = -a_i + U_i(t - phi);
//     order 2: v_i' = U_i (no actuation delay).
// The stability task's tests may reuse it: Characteristic(s) is the matrix whose determinant
// is the characteristic function.

#include <Eigen/Dense>

#include <complex>
#include <cstdint>
#include <map>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon::testing {

class DelayedFamilyReference {
 public:
  explicit DelayedFamilyReference(const PlatoonParams& params);
  // States per follower (3 or 4; order 2 uses z, v and leaves a unused at 0) and the size.
  int stride() const { return stride_; }
  Eigen::Index size() const { return stride_ * static_cast<Eigen::Index>(params_.n); }
  Eigen::Index index(std::int64_t i, int k) const { return stride_ * (i - 1) + k; }
  // A_k (followers' states) and B_k (size x 3: z_0, z_0', z_0'') by delay theta_k [s]; 0 is A_0.
  const std::map<double, Eigen::MatrixXd>& a() const { return a_; }
  const std::map<double, Eigen::MatrixXd>& b() const { return b_; }
  // sI - A_0 - sum_k A_k e^{-s theta_k}.
  Eigen::MatrixXcd Characteristic(std::complex<double> s) const;
  // T_i(s) = Z_i / Z_0 for i = 1..N: C Characteristic(s)^{-1} sum_k B_k e^{-s theta_k} (1, s, s^2)
  // by a dense LU with partial pivoting.
  std::vector<std::complex<double>> Transfer(std::complex<double> s) const;

 private:
  PlatoonParams params_;
  int stride_ = 3;
  std::map<double, Eigen::MatrixXd> a_, b_;
};

}  // namespace platoon::testing
