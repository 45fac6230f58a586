#pragma once
// Frequency domain: transfer functions of the platoon, their H-infinity norms, how the norms
// grow with N, and local string stability.
//
// Laplace transform of the vehicle model of Section 2 (x_i'' = -a_i v_i + u_i + d_i with the
// integral controller c_i' = eps_i, u_i = c_i, eps_i of eq. regerr in error coordinates),
// s^2 (s + a_i) Z_i = s U_i + s D_i with s U_i = -gx_i (Lx Z)_i - s gv_i (Lv Z)_i, gives for
// every follower
//   order 3:  (s^3 + a_i s^2) Z_i + gx_i (Lx Z)_i + s gv_i (Lv Z)_i = s D_i,
//   order 2:   s^2 Z_i          + gx_i (Lx Z)_i + s gv_i (Lv Z)_i =   D_i
// (the double integrator x_i'' = eps_i + d_i), i.e. P(s) Z = sigma(s) D with the tridiagonal
//   P(s) = alpha(s) I + Gx Lx + s Gv Lv,  alpha_i = s^3 + a_i s^2 (order 3) or s^2,
//   sigma(s) = s (order 3: the integrator rejects a constant force) or 1,
// whose rows come from Coupling::Assemble (model/coupling.h). On the path the leader's Z_0 is
// an input: it enters row 1 through the row's left-neighbour entry, so the leader-to-follower
// transfer functions solve P(s) Z = -P_{1,0}(s) Z_0 e_1. With leader coupling W (Coupling's
// LaplacianWeights::leader) every follower row i also measures z_0: P's diagonal holds
// gx_i (1 + W) + s gv_i (1 + W), and the right-hand side is the whole column -P_{.,0} =
// -P_{1,0} e_1 + W (gx_i + s gv_i)_i; one banded solve still gives every G_i (the
// single-vehicle recurrences serve the disturbance inputs, whose right-hand side is one
// column, and the leader input then takes the banded solve). On the ring (identical vehicles)
// P(s) is circulant and is diagonalized by the Fourier modes phi_m = 2 pi m / (N+1): mode m
// has the transfer function sigma(s) / mu_m(s), mu_m = alpha + gx lambda_x(phi_m) +
// s gv lambda_v(phi_m) (the eigenvalues of eq. lxc; mu_m(nu) = 0 is eq. chareqNoPlug).
//
// Costs: one transfer-function evaluation is one banded O(N) solve (PivotedTridiagonalLu on
// the path, CyclicTridiagonalLu on the ring) for all vehicles, or, for one vehicle, O(N)
// continuant recurrences (leading and trailing minors of P, in a scaled representation that
// neither overflows nor underflows) on the path and an O(N) mode sum on the ring. A dense
// state-space tool pays O(N^3) per frequency.

#include <complex>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/analysis/applicability.h"
#include "platoon/analysis/stability.h"
#include "platoon/analysis/stability_basis.h"
#include "platoon/model/coupling.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

// The input of a transfer function.
struct FrequencyInput {
  enum class Kind { kLeader, kDisturbance };
  Kind kind = Kind::kLeader;
  // Disturbance: the vehicle J whose force d_J is the input (path 1..N, ring 0..N).
  std::int64_t vehicle = 0;

  // "leader" (the leader's position Z_0; path only) or "disturbance:J".
  static FrequencyInput Parse(std::string_view field, std::string_view text);
  std::string Name() const;
};

// The output, per vehicle i.
enum class FrequencyOutput {
  kPosition,  // Z_i
  kError,     // Z_0 - Z_i, the paper's spacing error e_i
  kGap,       // Z_{i-1} - Z_i (on the ring, vehicle 0's predecessor is vehicle N)
};
FrequencyOutput ParseFrequencyOutput(std::string_view field, std::string_view text);
std::string_view FrequencyOutputName(FrequencyOutput output);

// Whether the transfer functions of (params, input, output) are defined here: the leader input
// needs a driven leader (topology path); the ring's modal form needs circulant Laplacians
// (identical vehicles). Leader coupling (path only) is included.
Applicability FrequencyResponseApplies(const PlatoonParams& params, const FrequencyInput& input);

// Transfer functions G_i(s) from one input to one output quantity of every vehicle.
class TransferFunction {
 public:
  // Validates params and the input (std::invalid_argument naming the field: "input" for a
  // disturbance vehicle outside 1..N on the path or 0..N on the ring) and applicability
  // (RequireApplies).
  TransferFunction(const PlatoonParams& params, FrequencyInput input, FrequencyOutput output);

  const PlatoonParams& params() const { return params_; }
  const FrequencyInput& input() const { return input_; }
  FrequencyOutput output() const { return output_; }
  bool ring() const { return ring_; }
  // The vehicles with an output: 1..N on the path, 0..N on the ring.
  std::int64_t first_vehicle() const { return ring_ ? 0 : 1; }
  std::int64_t last_vehicle() const { return params_.n; }

  // G_i(s) of every vehicle, first_vehicle()..last_vehicle(), by one banded LU solve. Returns
  // false (leaving `out` unspecified) when P(s) is singular (s is a pole; on the ring also
  // s = 0, the mean motion's pole) or the values are not finite in double (|G| > 1e308).
  bool EvaluateAll(std::complex<double> s, std::vector<std::complex<double>>& out) const;

  // G_i(s) of one vehicle: path by the continuant recurrences, ring by the mode sum. Infinite
  // or NaN only at a pole or beyond the range of double (see LogMagnitude).
  std::complex<double> Evaluate(std::complex<double> s, std::int64_t vehicle) const;

  // ln |G_i(j omega)| without overflow: finite even where |G| exceeds the double range
  // (exponentially growing platoons); -inf where G is exactly zero, +inf at a pole. The leader
  // input with leader coupling reads the banded solve, whose values must fit in double (+inf
  // beyond |G| ~ 1e308).
  double LogMagnitude(double omega, std::int64_t vehicle) const;
  // LogMagnitude at count frequencies omega[0..count) into out (path: several per sweep).
  void LogMagnitudes(const double* omega, std::int64_t count, std::int64_t vehicle,
                     double* out) const;
  // ln |G_i(j omega)| for locating peaks: identical vehicles, leader input, last vehicle (path):
  // the closed form theta_N = r_+^(N-1) [...] of the leading minors, O(1) per frequency, whose
  // relative error grows to about N eps |G| next to a resonance (harmless for finding where
  // the peaks are; ComputeHinf evaluates every candidate exactly); LogMagnitudes otherwise.
  void ScreenLogMagnitudes(const double* omega, std::int64_t count, std::int64_t vehicle,
                           double* out) const;
  // ln G_i(j omega) = ln |G_i| + i arg G_i (arg in (-pi, pi]), equally without overflow.
  std::complex<double> Log(double omega, std::int64_t vehicle) const;

  // Limit of G_i(j omega) for omega -> infinity (every G_i is proper): the leader input passes
  // straight to Z_0 itself, so error_i -> 1 and gap_1 -> 1; everything else -> 0.
  std::complex<double> HighFrequencyLimit(std::int64_t vehicle) const;

  // Upper bound R on the modulus of every pole (every eigenvalue of the system): for |s| > R
  // the term s^order dominates P(s) (a Cauchy-type bound on the matrix polynomial).
  double PoleBound() const { return pole_bound_; }

  // det P(s) of the path's follower rows as m 2^e (|m| in [0.5, 1) or 0), by the continuant
  // recurrence; the argument principle of DecideFrequencyStability counts its zeros.
  std::complex<double> PathDeterminant(std::complex<double> s, std::int64_t* exponent) const;

  // The real rows of the coupling from Coupling::Assemble, index k for row k + 1 on the path
  // and row k on the ring: kx = Gx Lx, kv = Gv Lv and the frictions (order 3).
  // With leader coupling W (path), kx_leader and kv_leader hold each row's leader weights gx_i W
  // and gv_i W (row k + 1 of -P_{., 0}), which the diagonals include.
  struct Rows {
    std::vector<double> kx_sub, kx_diag, kx_sup, kv_sub, kv_diag, kv_sup, friction;
    bool leader_coupled = false;
    std::vector<double> kx_leader, kv_leader;
  };
  const Rows& rows() const { return rows_; }
  // Identical vehicles: rows 1..N-1 of P(s) are equal (Coupling::uniform()).
  bool uniform() const { return uniform_; }

  // Path, leader input: ln |G_k / G_{k-1}| of the gap transfer functions for k = 2..N at
  // s = j omega (out[k - 2]), from one backward sweep of trailing minors (see ComputeHinf);
  // with leader coupling from the gaps of one banded solve (the output must then be gap).
  void GapRatioLogs(double omega, std::vector<double>& out) const;
  double GapRatioLog(double omega, std::int64_t k) const;

 private:
  // G_i(s) as m 2^e (path) at `count` values of s: the minors' formulas of the tridiagonal
  // inverse, several frequencies per sweep.
  void PathEntries(const std::complex<double>* s, int count, std::int64_t vehicle,
                   std::complex<double>* mantissa, std::int64_t* exponent) const;
  std::complex<double> RingEntry(std::complex<double> s, std::int64_t vehicle) const;
  std::complex<double> Sigma(std::complex<double> s) const;
  // Path, leader input with leader coupling: the right-hand side is a whole column, so single
  // vehicles are read from EvaluateAll.
  bool FullColumnInput() const;
  std::complex<double> FromBandedSolve(std::complex<double> s, std::int64_t vehicle) const;

  PlatoonParams params_;
  Coupling coupling_;
  FrequencyInput input_;
  FrequencyOutput output_;
  bool ring_ = false;
  bool uniform_ = false;
  int order_ = 3;
  double pole_bound_ = 0.0;
  Rows rows_;
  // Ring: e^{2 pi i k / (N+1)} and e^{2 pi i k / (N+1)} - 1 (accurate for small angles) for
  // k = 0..N, and the Laplacian eigenvalues gx lambda_x(phi_m), gv lambda_v(phi_m).
  std::vector<std::complex<double>> unit_, unit_minus_one_, lambda_x_, lambda_v_;
};

// Ring only: the transfer function sigma(s) / mu_m(s) of Fourier mode m (0..N) from the modal
// force to the modal position. Throws std::invalid_argument when CircularSpectrumApplies()
// says no, and for m outside 0..N.
std::complex<double> CircularModeTransfer(const PlatoonParams& params, std::int64_t m,
                                          std::complex<double> s);

// How the stability of the path platoon is decided.
enum class StabilityMethod {
  // Identical vehicles: kArgument. Per-vehicle parameters: kArgument when order * N^2 <=
  // 5e7 (N <= 4082 for order 3), otherwise undecided (the count then costs O(N^2)).
  kAuto,
  // ComputePathSpectrum (stability.h): the dense eigenvalues of the follower block, O(N^3),
  // for N <= dense_cap. Ill-conditioned for asymmetric Laplacians (its caveat): at rho_x =
  // rho_v = 0.4, N = 300 it reports max Re = +0.024 where the exact value is -0.0356.
  kDense,
  // The argument principle on det P(j omega) (see DecideFrequencyStability).
  kArgument,
};

struct StabilityVerdict {
  std::optional<bool> stable;  // absent: undecided (see reason)
  // kArgument, kDense or kCircularModes (here); a family member's verdict (commands) may be
  // kVehicleBlocks or kUndecided.
  StabilityBasis method = StabilityBasis::kUndecided;
  // Number of poles in the closed right half plane (path), or of unstable circular modes'
  // roots (ring); -1 when undecided.
  std::int64_t unstable_poles = -1;
  // Dense and circular methods: max Re over the poles (the ring: over the non-trivial modes).
  std::optional<double> max_real;
  std::string reason;            // why not stable or why undecided; empty when stable
  std::int64_t evaluations = 0;  // determinant evaluations of the argument principle
  // Poles -damping + j omega (omega > 0) closer to the imaginary axis than 1e-3 |omega|: their
  // peaks are narrower than any practical grid's spacing and can hide between its points behind
  // a neighbouring peak, so ComputeHinf refines around each of them as well. The argument
  // principle finds them where the phase of det P turns fastest (rate ~ 1 / damping); the dense
  // and circular methods read them off the eigenvalues.
  struct NearAxisPole {
    double omega = 0.0, damping = 0.0;
  };
  std::vector<NearAxisPole> near_axis_poles;
  // Where the slowest poles begin to shape the response [rad/s]: the argument principle's
  // first frequency at which arg det P(j omega) has turned by pi / 2 from its value at 0 (a
  // pole pair near the axis turns it by pi at its frequency), the dense method's smallest
  // |pole|; 0 when not known (circular modes, undecided). ComputeHinf extends its automatic
  // grid below it.
  double first_turn = 0.0;
};

struct FrequencyOptions {
  // The frequency grid: `points` log-spaced frequencies in [omega_min, omega_max] [rad/s]. 0
  // (default) takes the automatic grid: omega_min = 0.01 omega_1 with omega_1 = (pi / 2N)
  // sqrt(min gx / max a) (order 3; sqrt(min gx) for order 2), the lowest mode's frequency of
  // the path, omega_max = 4 R (PoleBound), and 250 points per decade. The H-infinity norm
  // searches [omega_min, omega_max] on this grid with every interval cut to at most the
  // automatic grid's width (the given points kept), so that a coarse grid sets the range of the
  // search, not how well it resolves the peak (ComputeHinf).
  double omega_min = 0.0;
  double omega_max = 0.0;
  std::int64_t points = 0;
  StabilityMethod stability = StabilityMethod::kAuto;
  std::int64_t dense_cap = 400;  // kDense: the largest N
  // Threads for the single-vehicle evaluations of the norm search (0: all hardware threads);
  // the result is the same for any count.
  int threads = 0;

  // omega_min, omega_max both 0 or 0 < omega_min < omega_max, finite; points 0 or in
  // [2, 1e7]; dense_cap >= 1; threads >= 0. Throws std::invalid_argument naming the field.
  void Validate() const;
};

// Stability of the system behind the transfer functions: every pole in the open left half
// plane.
//
// Path: the poles are the zeros of det P(s), the eigenvalues of the follower block of
// eq. overallSystemPath (order N of them per derivative). They are counted by the argument
// principle: with no zero on the imaginary axis, arg det P(j omega) grows by (n_L - n_R) pi / 2
// from omega = 0 to infinity (n_L + n_R = order N; P has real coefficients). The phase is
// followed on an adaptive frequency path from 0 (det P(0) = det(Gx Lx), real) to omega_end =
// 8 order N R, beyond which arg(det P(j w) / (j w)^(order N)) stays within pi / 16 of 0 and is
// taken as the remaining change. A step is accepted only when the phase cannot have wound
// unseen:
//  - identical vehicles: rows 1..N-1 of P are equal, so det P = [r1^(N-1) (p_N r1 - e_N) -
//    r2^(N-1) (p_N r2 - e_N)] / (r1 - r2) with r1,2 the roots of r^2 - p r + e (p, e the
//    interior diagonal and sub * super products, p_N, e_N those of row N). The fast rotation
//    (N-1) arg r1 is followed through arg r1, which varies slowly, and (r2/r1)^(N-1) through
//    arg(r2/r1) wherever it is not negligible, so a step is O(1) work and the steps are small
//    only where |r2/r1|^(N-1) is not small (near omega = 0 for rho_x = 1/2, about sqrt(N)
//    steps of order 1/N there) and near near-axis poles (bisection down to their width).
//    Where r1 and r2 nearly coincide (|r1 - r2| < 1e-6 |r1|) the next mode is used.
//  - per-vehicle parameters, and next to double roots: det P by the O(N) continuant with
//    steps of at most R / (16 order N) below R (several per pole, whose imaginary parts are
//    about R / N apart); O(N^2) in all.
// Unlike the dense eigenvalues, the continuant is backward stable entry by entry, so the count
// stays right for strongly asymmetric Laplacians whose eigenvalues are too ill-conditioned to
// compute. A pole within about 1e-13 omega of the axis (or on it) leaves the result undecided
// (reported as not stable), as does a phase total that is not a whole number of quarter turns.
//
// Ring: the non-trivial modes m = 1..N are stable iff CircularMaxReal < 0 (eq. chareqNoPlug);
// mode 0, the ring's mean motion, has the poles 0, 0 (and -a) and is not seen by the error
// and gap outputs; the position output keeps its pole at s = 0, so it is never stable.
StabilityVerdict DecideFrequencyStability(const PlatoonParams& params, const FrequencyInput& input,
                                          FrequencyOutput output,
                                          const FrequencyOptions& options = {});

struct VehicleNorm {
  std::int64_t vehicle = 0;
  // sup over omega >= 0 of |G_i(j omega)|; absent when not stable (see HinfResult::reason) or
  // when larger than the double range (then only log_hinf_norm is finite).
  std::optional<double> hinf_norm;
  double log_hinf_norm = 0.0;  // ln of the norm (finite also when hinf_norm overflows)
  // Frequency of the supremum [rad/s]: 0, a peak, or +inf when it is the limit omega -> inf.
  double peak_frequency = 0.0;
};

struct StringStability {
  bool stable = false;             // every ||G_i / G_{i-1}||_inf <= 1 (Ploeg et al.)
  std::int64_t worst_vehicle = 0;  // i with the largest ratio norm
  double worst_value = 0.0;
  double worst_frequency = 0.0;
};

struct HinfResult {
  StabilityVerdict stability;
  // Why the norms are absent (not stable, undecided, or the position output of the ring).
  std::string reason;
  std::vector<VehicleNorm> per_vehicle;  // in the order asked
  // Output gap only: the ratios G_i / G_{i-1} of consecutive gaps, i = 2..N (path) or every
  // member (ring); absent with string_stability_reason otherwise.
  std::optional<StringStability> local_string_stability;
  std::string string_stability_reason;
  // The search grid used and the number of single-vehicle evaluations (grid and refinement).
  double omega_min = 0.0, omega_max = 0.0;
  std::int64_t points = 0;
  std::int64_t evaluations = 0;
  bool stopped = false;  // `stop` ended the search: the norms are incomplete, not a result
};

// H-infinity norms sup_{omega >= 0} |G_i(j omega)| of the vehicles `vehicles` (empty: the last
// one). Method: |G| on the log-spaced search grid (a given grid subdivided to 250 points per
// decade, FrequencyOptions), plus omega = 0 and the limit omega -> inf;
// the automatic grid is extended down to 0.01 StabilityVerdict::first_turn where that lies
// below ten times its start (poles slower than the path's lowest mode at rho_x = 1/2).
// Every local maximum of the sampled curve (above rounding noise, and not so far below the
// largest sample that no pole damped by more than 1e-3 |s| could lift it to the top: a factor
// 100 sqrt(1 + (d / 2e-3)^2) for the grid's relative spacing d) is refined inside its two grid
// intervals by Brent's method (golden section with parabolic steps) on |G|^-2, which is locally
// quadratic in omega next to a lightly damped pole, until the value is fixed to 1e-10 relative
// (or omega to 1e-11 relative); so is a window of +-20 dampings around every near-axis pole of
// the stability verdict (StabilityVerdict::near_axis_poles), whose peak can hide between grid
// points behind a neighbouring one. The grid must be finer than the spacing of the other peaks
// that matter: the automatic grid (250 per decade, 0.9%) resolves the lowest ~100 modes of the
// path, whose frequencies are about k / N apart; higher modes are more damped and merge.
// Identical vehicles, leader input, last vehicle, no leader coupling: the whole search runs on
// the O(1) closed form (ScreenLogMagnitudes) and the peaks within 1e-4 + 1e-13 N^2 (in ln) of
// the largest are polished with the exact sweeps; only exact values are reported. More than
// eight vehicles: the grid is sampled by one banded solve per frequency for all of them, then
// each is refined with its own sweeps.
//
// When output is kGap (path, leader input), also the local string stability: ||G_i /
// G_{i-1}||_inf for every vehicle i = 2..N, where G_i / G_{i-1} = -sub_{i-1} gamma_i /
// gamma_{i-1} (trailing minors, see PathEntries), so one backward sweep gives every ratio at one
// frequency. The ratios are sampled on the grid and on 16 extra points inside the two grid
// intervals of every local maximum of any ratio (the interior vehicles' ratios nearly coincide
// and share these brackets), and the eight largest peaks are refined by Brent's method. The
// worst value is therefore exact for those eight; a vehicle outside them could exceed it only
// by a peak narrower than the sub-grid (0.1% in omega with the automatic grid). Cost: about
// points + 16 x (brackets) sweeps of O(N); 0.8 s at N = 2000.
//
// `stop` (may be empty) is polled before every evaluation of O(N) work (a few milliseconds at
// most); when it says stop, the result comes back with `stopped` and without its norms.
//
// Throws std::invalid_argument for invalid parameters, options, input or vehicles (field
// "vehicles": outside first_vehicle()..last_vehicle()).
HinfResult ComputeHinf(const PlatoonParams& params, const FrequencyInput& input,
                       FrequencyOutput output, const std::vector<std::int64_t>& vehicles = {},
                       const FrequencyOptions& options = {},
                       const std::function<bool()>& stop = {});

struct GrowthPoint {
  std::int64_t n = 0;
  std::optional<double> hinf_norm;  // of vehicle N (the last)
  double log_hinf_norm = 0.0;
  double peak_frequency = 0.0;
  std::string reason;  // when hinf_norm is absent
};

// The growth class of ||G_N||_inf over N (ComputeHinfGrowth); GrowthClassName gives its word in
// every output: "bounded", "polynomial", "exponential".
enum class GrowthClass { kBounded, kPolynomial, kExponential };
std::string_view GrowthClassName(GrowthClass growth_class);

struct GrowthFit {
  GrowthClass growth_class = GrowthClass::kPolynomial;
  double exponent = 0.0;              // p: least-squares slope of ln ||G|| against ln N
  double rate = 0.0;                  // r: least-squares slope of ln ||G|| against N (per vehicle)
  double power_residual = 0.0;        // sum of squared residuals of the ln-ln fit
  double exponential_residual = 0.0;  // of the ln-linear fit
};

struct HinfGrowth {
  std::vector<GrowthPoint> points;
  std::optional<GrowthFit> growth;
  std::string reason;    // when growth is absent
  bool stopped = false;  // `stop` ended the run before every size was done (no growth)
};

// ||G_N||_inf of the last vehicle for each N of `ns` (the other parameters from `params`) and
// the growth class of the norms. Decision rule (at least three sizes with a norm, spanning a
// factor >= 2 in N):
//  - "bounded" when p < 0.1: over the range the norm grows slower than N^0.1;
//  - "exponential" when the ln-linear fit has the smaller residual and the norm grew more than
//    100 times faster than N from the smallest to the largest size: ||G|| (N_max) / ||G||
//    (N_min) > 100 N_max / N_min (a polynomial N^p over a factor F in N grows F^p, which this
//    excludes for p <= 1 + log(100) / log(F));
//  - "polynomial" otherwise.
// A size whose norm is absent (unstable, undecided) leaves the class absent with its reason.
// `stop` (may be empty) is polled before each size; when it says stop, the sizes done so far
// are returned with `stopped`. `platoon_of_size` (may be empty) gives the platoon of size N
// (e.g. the same --spread and seed drawn for every N, stability.h); empty, it is `params` with
// n = N, whose per-vehicle arrays then describe one size only.
HinfGrowth ComputeHinfGrowth(const PlatoonParams& params, const FrequencyInput& input,
                             FrequencyOutput output, const std::vector<std::int64_t>& ns,
                             const FrequencyOptions& options = {},
                             const std::function<bool()>& stop = {},
                             const PlatoonOfSize& platoon_of_size = {});

// The growth class of norms given by `norm_at(n)` for each N of `ns` (a point whose reason is
// set has no norm; none: stopped within that size), by the decision rule of ComputeHinfGrowth;
// `stop` as there. The model family's growth (family_frequency.h) is this rule on its own norms.
HinfGrowth ComputeGrowth(const std::vector<std::int64_t>& ns,
                         const std::function<std::optional<GrowthPoint>(std::int64_t n)>& norm_at,
                         const std::function<bool()>& stop = {});

// The log-spaced grid of `options` for `tf` (automatic when options.points == 0).
std::vector<double> FrequencyGrid(const TransferFunction& tf, const FrequencyOptions& options);

}  // namespace platoon
