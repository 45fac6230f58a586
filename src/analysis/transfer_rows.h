#pragma once
// Internal to the frequency files of the analysis layer: the rows of P(s) at one s, and the
// roots of the identical-vehicle recurrence behind the closed forms (the transfer function's
// screen, the argument principle's phase path).

#include <cstddef>

#include "platoon/analysis/frequency.h"
#include "platoon/model/coupling.h"
#include "scaled_complex.h"

namespace platoon::frequency_detail {

// The real rows of P(s) from the coupling (TransferFunction::Rows: path rows 1..N at index
// i - 1, ring rows 0..N at index i).
TransferFunction::Rows AssembleTransferRows(const Coupling& coupling);

// The pole bound R of TransferFunction::PoleBound for these rows: every eigenvalue |s| < R.
double PoleBoundOf(const TransferFunction::Rows& rows, int order);

// alpha(s) of eq. vehmod in the Laplace domain: s^2 (s + a) for order 3, s^2 for order 2.
inline cd AlphaOf(int order, double friction, cd s) {
  return order == 3 ? s * s * (s + friction) : s * s;
}

struct RowAt {
  cd diag, sub, sup, alpha;
};

// `alpha` is the row's sum diag + sub + sup, the part that the structured recurrences keep
// apart from the neighbours' weights: the vehicle's alpha(s), plus with leader coupling the
// leader's weights gx W + s gv W (the diagonal's extra W that no neighbour balances).
inline RowAt RowOf(const TransferFunction::Rows& r, int order, std::size_t k, cd s) {
  cd alpha = AlphaOf(order, order == 3 ? r.friction[k] : 0.0, s);
  if (r.leader_coupled) alpha += r.kx_leader[k] + s * r.kv_leader[k];
  return {alpha + r.kx_diag[k] + s * r.kv_diag[k], r.kx_sub[k] + s * r.kv_sub[k],
          r.kx_sup[k] + s * r.kv_sup[k], alpha};
}

// Identical vehicles: the roots r of r^2 - d r + e (d = diag, e = sub sup of an interior row),
// whose powers give the leading minors, theta_k = (r_+^(k+1) - r_-^(k+1)) / (r_+ - r_-), and
// t = r + sup. With zero row sums d = alpha - sub - sup, so the discriminant is alpha (alpha -
// 2 (sub + sup)) + (sub - sup)^2, free of the cancellation of d^2 - 4 e (which loses every digit
// as omega -> 0 for rho_x = 1/2); the smaller r and t come from the products r_+ r_- = e and
// t_+ t_- = sup alpha.
struct UniformRoots {
  cd big, small, diff, t_big, t_small;  // |big| >= |small|, diff = big - small
};

inline UniformRoots RootsOf(const RowAt& in) {
  const cd alpha = in.alpha, sub = in.sub, sup = in.sup;
  const cd d = alpha - sub - sup, e = sub * sup;
  const cd root = std::sqrt(alpha * (alpha - 2.0 * (sub + sup)) + (sub - sup) * (sub - sup));
  const cd plus = 0.5 * (d + root), minus = 0.5 * (d - root);
  const bool plus_big = std::abs(plus) >= std::abs(minus);
  UniformRoots u;
  u.big = plus_big ? plus : minus;
  if (u.big == 0.0) return u;
  u.small = e / u.big;
  u.diff = plus_big ? root : -root;
  const cd tp = 0.5 * (alpha + sup - sub + root), tm = 0.5 * (alpha + sup - sub - root);
  const bool tp_big = std::abs(tp) >= std::abs(tm);
  const cd t_big_root = tp_big ? tp : tm;  // belongs to r_+ when tp_big, else to r_-
  const cd t_other = t_big_root == 0.0 ? cd(0.0) : sup * alpha / t_big_root;
  const cd t_plus = tp_big ? t_big_root : t_other, t_minus = tp_big ? t_other : t_big_root;
  u.t_big = plus_big ? t_plus : t_minus;
  u.t_small = plus_big ? t_minus : t_plus;
  return u;
}

}  // namespace platoon::frequency_detail
