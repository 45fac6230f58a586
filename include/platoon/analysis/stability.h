#pragma once
// Stability of the platoon: the conditions of Theorem stability-3rd-order (circular system,
// all N), the dense spectrum of the path system, and a numerical probe of flock stability
// (Definition of flock stability, Section 3: max_t |z_0 - z_N| sub-exponential in N).

#include <complex>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "platoon/analysis/applicability.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

// Theorem stability-3rd-order: all non-trivial eigenvalues of the circular system
// (eq. overallSystemCircle) have negative real part for every N iff
//   I.   a > 0, gx > 0, gv > 0 and a > gx / gv,
//   II.  rho_x = 1/2,
//   III. |1 - 2 rho_v| < (a gv - gx) / sqrt(2 gv^3).
struct StabilityConditions {
  bool friction_positive = false;     // a > 0
  bool gx_positive = false;           // gx > 0
  bool gv_positive = false;           // gv > 0
  bool friction_above_ratio = false;  // a > gx / gv (false when gv <= 0)
  bool condition_i = false;           // all four above

  double beta_x = 0.0;  // 1 - 2 rho_x
  // II, accepting |rho_x - 1/2| <= 1e-12 so that a value parsed from text as 0.5 counts.
  bool condition_ii = false;

  double beta_v = 0.0;  // 1 - 2 rho_v
  // (a gv - gx) / sqrt(2 gv^3); NaN when gv <= 0.
  double margin = 0.0;
  bool condition_iii = false;  // |beta_v| < margin

  // Infimum of the frictions a for which I-III hold with gx, gv, rho_x, rho_v fixed:
  // III solved for a, a > (gx + |beta_v| sqrt(2 gv^3)) / gv, which also implies a > gx/gv.
  // Present only when gx > 0, gv > 0 and II holds (otherwise no friction helps).
  std::optional<double> critical_friction;
  // The open interval of rho_v for which III holds, ((1 - margin)/2, (1 + margin)/2)
  // intersected with [0, 1]; absent when margin <= 0 or NaN.
  std::optional<std::pair<double, double>> rho_v_range;

  bool stable = false;  // I && II && III
  // Plain language: which conditions fail and by how much, or why the platoon is stable.
  std::string verdict;
};

// Evaluates Theorem stability-3rd-order for `params` (the topology is irrelevant: the theorem
// is about the circular system and, by Assumption flockUnstab, informs the path system).
// Where StabilityTheoremApplies() says no (order 2, per-vehicle parameters) it throws
// std::invalid_argument with the reason; invalid parameters throw std::invalid_argument.
StabilityConditions CheckStability(const PlatoonParams& params);

struct PathSpectrum {
  // The order * N eigenvalues of the follower block of the path system matrix.
  std::vector<std::complex<double>> eigenvalues;
  double max_real = 0.0;  // max Re over `eigenvalues`
};

// Eigenvalues (Eigen::EigenSolver, dense, O((order N)^3)) of the path system matrix
// eq. overallSystemPath with the leader's rows and columns removed: the leader is driven
// independently, so its own modes (0, 0, -a) are not modes of the platoon.
// params.topology is ignored (this is always the path).
//
// Caveat: the path matrix is far from normal (its Laplacians are non-symmetric Toeplitz-like
// with a boundary row), so its eigenvalues alone do not tell the transient growth: the system
// can be asymptotically stable with max_real < 0 and still amplify the leader's step
// exponentially in N (flock instability, see ProbeFlockStability). For the same reason the
// computed eigenvalues of large, strongly asymmetric platoons carry large rounding errors.
//
// Cost: Eigen's dense real Schur form of a (order N)-square matrix; about 1 s at N = 250 and
// 10 s at N = 500 for order 3 on one core, growing like N^3 (the default cap, 2000, is many
// minutes). Throws std::invalid_argument naming `n` when N > size_cap, and for invalid
// parameters.
PathSpectrum ComputePathSpectrum(const PlatoonParams& params, std::int64_t size_cap = 2000);

// The flock probe's growth of max_t |z_0 - z_N| in N; FlockGrowthName gives its word in every
// output: "exponential", "sub-exponential".
enum class FlockGrowth { kExponential, kSubExponential };
std::string_view FlockGrowthName(FlockGrowth growth);

struct FlockProbe {
  std::vector<std::int64_t> n;  // the ladder of platoon sizes N
  // max_t |z_0(t) - z_N(t)| over the horizon, per N; for a diverged run, up to the stop.
  std::vector<double> max_error;
  std::vector<bool> diverged;   // the run stopped at the simulator's divergence bound
  std::vector<double> horizon;  // simulated time per N [s]
  FlockGrowth growth = FlockGrowth::kSubExponential;
  // Least-squares fits over the runs that did not diverge: log max_error = c0 +
  // exponential_rate N and log max_error = c1 + power_exponent log N; `*_residual` is the sum
  // of squared residuals. NaN (like excess_over_quadratic) when fewer than two runs finished.
  double exponential_rate = 0.0;
  double power_exponent = 0.0;
  double exponential_residual = 0.0;
  double power_residual = 0.0;
  // (max_error / N^2 at the last finished run) / (the same at the first): how much faster than
  // N^2 the error grew.
  double excess_over_quadratic = 0.0;
  double wall_seconds = 0.0;
};

// The default ladder of ProbeFlockStability.
std::vector<std::int64_t> DefaultFlockLadder();  // 25, 50, 100, 200, 400

// Numerical test of flock stability (Definition of flock stability, Section 3): for each N of
// `ladder` the path platoon with the parameters of `params` (topology ignored) is simulated
// for the leader step (eq. initCond) and max_t |z_0 - z_N| recorded, over a horizon of eight
// half periods, 8 N (1/|c+| + 1/|c-|) (eq. period, eq. velc) when the signal velocities are
// real, else 20 N seconds.
//
// Rule: the growth is "exponential" when some run diverged (the simulator's divergence bound,
// 1e6 N, was exceeded), or when both
//   (a) the exponential fit has the smaller residual than the power-law fit, and
//   (b) excess_over_quadratic > 10, i.e. the error grew more than ten times faster than N^2
//       from the first to the last finished rung (a flock-stable platoon grows like N,
//       eq. time);
// otherwise "sub-exponential". (b) keeps a polynomial that happens to fit an exponential
// slightly better over a short ladder from being called exponential.
//
// The ladder needs at least two sizes, strictly increasing, each >= 1; otherwise
// std::invalid_argument naming `flock_n`. Order 2 is accepted (the double integrator).
// `stop` (may be empty) is polled after every step; once it returns true the probe ends early
// with the sizes done so far (its verdict then means nothing).
//
// Heterogeneous platoons: flock stability is a statement about a family of platoons, one per N.
// `platoon_of_size` (may be empty) gives the member of size N (e.g. parameters drawn with the
// same spread and seed for every N); empty, the member is `params` with n = N, which needs
// identical vehicles (fixed per-vehicle arrays describe one size only: std::invalid_argument
// naming `per_vehicle`). The horizon is then that of the nominal platoon, the scalars of
// `params` (FlockProbeApplies).
using PlatoonOfSize = std::function<PlatoonParams(std::int64_t n)>;
FlockProbe ProbeFlockStability(const PlatoonParams& params,
                               const std::vector<std::int64_t>& ladder = DefaultFlockLadder(),
                               const std::function<bool()>& stop = {},
                               const PlatoonOfSize& platoon_of_size = {});

// Whether ProbeFlockStability can build its family from `params` alone: identical vehicles
// (per-vehicle parameters need `platoon_of_size`).
Applicability FlockProbeApplies(const PlatoonParams& params);

}  // namespace platoon
