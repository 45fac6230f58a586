#pragma once
// The rightmost characteristic roots of a linear delay equation x'(t) = sum_k A_k x(t - tau_k)
// by Chebyshev collocation of the solution operator's infinitesimal generator (Breda, Maset and
// Vermiglio, SIAM J. Sci. Comput. 27 (2005) 482-495; issue 24, item 2): the reference of the
// delayed platoon's roots, for small platoons.
//
// With tau = max_k tau_k and the M + 1 Chebyshev points theta_j = (tau / 2)(cos(j pi / M) - 1)
// (theta_0 = 0, theta_M = -tau), the generator's discretization acts on the values u_j of the
// history at theta_j: block row 0 is the equation, sum_k A_k sum_l l_l(-tau_k) u_l (l_l the
// Lagrange basis on the points, barycentric), block rows j = 1..M are the derivative of the
// interpolant, sum_l D_jl u_l (D the Chebyshev differentiation matrix scaled by 2 / tau). Its
// n (M + 1) eigenvalues (Eigen's dense EigenSolver) approximate the characteristic roots, the
// rightmost with spectral accuracy in M. Convergence is checked: the roots of M and of M + 4
// nodes (growing by 4 until they agree or the size cap) agree on the `count` rightmost roots and
// on every root with Re >= -convergence_margin to `tolerance` (relative to max(1, |lambda|)).
// Without delays the generator is A_0 itself (its eigenvalues).

#include <Eigen/Dense>

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

struct DelayTerm {
  double tau = 0.0;  // [s] >= 0
  Eigen::MatrixXd a;
};
struct DelayEquation {
  std::vector<DelayTerm> terms;  // same square size
};

struct CollocationOptions {
  int nodes = 12;                 // M of the first discretization, >= 2
  int count = 6;                  // the rightmost roots reported
  double tolerance = 1e-6;        // the agreement of two node counts
  std::int64_t max_size = 1600;   // the largest n (M + 1) solved (dense: O(size^3))
  double convergence_margin = 1.0;  // roots with Re >= -margin must agree too
  // Throws std::invalid_argument naming the field.
  void Validate() const;
};

struct CollocationRoots {
  // The `count` roots with the largest real parts (conjugates both), Re descending; empty with
  // the reason when not computed or not converged.
  std::vector<std::complex<double>> rightmost;
  std::int64_t unstable = -1;  // roots with Re >= 0 (converged), -1 when not computed
  int nodes = 0;               // M of the reported roots (the larger of the two that agreed)
  double agreement = 0.0;      // max relative distance between the two node counts' roots
  std::string reason;          // why rightmost is empty
};

// The roots of `equation` (all terms the same size, taus >= 0).
CollocationRoots CollocationSpectrum(const DelayEquation& equation,
                                     const CollocationOptions& options = {});

// The delay equation of a member of the model family over its followers' states
// (FamilyModel::VisitDelayed; the leader's inputs dropped): one term per distinct delay.
DelayEquation FamilyDelayEquation(const PlatoonParams& params);

// CollocationSpectrum of FamilyDelayEquation, refused with the reason when blocks x N x
// (nodes + 1) exceeds options.max_size.
CollocationRoots FamilyRightmostRoots(const PlatoonParams& params,
                                      const CollocationOptions& options = {});

}  // namespace platoon
