#pragma once
// The transfer functions of the model family (model/family.h) on the path: T_i(s) = Z_i / Z_0 from
// the leader's position to every follower's, and det P(s) of the Laplace form.
//
// The Laplace form of row i (FamilyModel::Own, Feed) is a banded system P(s) Z = b(s) Z_0 in
// Z_1..Z_N with r sub-diagonals and one super-diagonal; one pivoted banded solve
// (linalg/banded_lu.h) gives every T_i at one frequency in O(N r^2). Eliminating each vehicle's
// internal states (z' = v, v' = a, a' = -p a + q U[, h U' = -U + fb + F]) multiplies the
// characteristic polynomial by positive constants only, so det P(s) = c det(sI - A), c > 0,
// degree blocks x N: the argument principle of family_stability.h counts its zeros.
// With delays (model/family.h) the rows carry the factors e^{-s tau}: T_i stays exact at every s,
// and det P(s) is the entire function whose zeros are the delay equation's characteristic roots.

#include <complex>
#include <cstdint>
#include <optional>
#include <vector>

#include "platoon/model/family.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

class FamilyTransfer {
 public:
  // Validates params; path only.
  explicit FamilyTransfer(const PlatoonParams& params);
  // T_i(s) = Z_i / Z_0 for i = 1..N into out[i - 1]. False where the banded matrix is singular
  // (s is a pole) or a value is not finite.
  bool EvaluateAll(std::complex<double> s, std::vector<std::complex<double>>& out) const;
  // det P(s) as arg in (-pi, pi] and ln |det P|, from the pivots of one banded elimination (no
  // overflow); absent where P(s) is singular (s is a pole).
  struct Determinant {
    double arg = 0.0, log_abs = 0.0;
  };
  std::optional<Determinant> DeterminantAt(std::complex<double> s) const;
  // The pivots u_kk of P(s) = LU without row exchanges, each divided by its row's diagonal
  // D_k(s) (FamilyModel::Own): det P = prod D_k prod out[k]. Where every row of P is strictly
  // diagonally dominant the ratios lie in the disc |out[k] - 1| <= max_i sum_{j != i} |P_ij| /
  // |D_i| (analysis/delay_stability.h). False on a zero pivot or a zero D_k.
  bool UnpivotedRatios(std::complex<double> s, std::vector<std::complex<double>>& out) const;
  // The degree of det P: blocks x N.
  std::int64_t degree() const { return model_.blocks() * model_.n(); }
  // R = ||D^-1 A D||_inf of the followers' system matrix (model/system_matrix.h) balanced by a
  // diagonal D (Osborne's iteration), which bounds the modulus of every pole. 0 for a delayed
  // member (model/family.h), whose characteristic function has infinitely many zeros.
  double PoleBound() const { return pole_bound_; }
  const FamilyModel& model() const { return model_; }

 private:
  template <class System>
  void Assemble(std::complex<double> s, System& a) const;
  double BalancedNorm() const;
  FamilyModel model_;  // its rows cached (FamilyModel::CacheRows)
  double pole_bound_ = 0.0;
};

}  // namespace platoon
