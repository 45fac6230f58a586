#pragma once
// Helpers shared by the tests: independent reference solutions, running the CLI, temp dirs.

#include <Eigen/Dense>

#include <complex>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/simulator.h"

namespace platoon::testing {

// exp(M t) y0 with Eigen's matrix exponential (Pade with scaling and squaring), where M is
// assembled here from the paper's Laplacians independently of the library's SystemMatrix.
Eigen::VectorXd ExpmSolution(const PlatoonParams& params, const Eigen::VectorXd& y0, double t);

// The full state (blocks of N+1 as in SystemMatrix) of `scenario` at time t from the matrix
// exponential: on the ring exp(M t) y0; on the path the leader's acceleration is constant
// between the profile's points, which exp carries exactly with the leader's z'' row replaced
// by z_0''' = 0 (order 3) or with one extra state c' = 0 driving z_0'' = c (order 2), one
// segment at a time. No disturbances.
// `extended`: the same in long double (64-bit mantissa), for a strongly non-normal model whose
// exponential in double loses digits relative to the state (its error scales with
// |exp(M t)|, which may exceed |y| by orders of magnitude).
Eigen::VectorXd ReferenceState(const PlatoonParams& params, const Scenario& scenario, double t,
                               bool extended = false);

// The dense system matrix of eq. overallSystemPath / overallSystemCircle, built in the test
// (per-vehicle parameters included: row i uses vehicle i's gains, friction and asymmetries).
Eigen::MatrixXd ReferenceSystemMatrix(const PlatoonParams& params);

// exp(M t) (Eigen's Pade with scaling and squaring), instantiated here once.
Eigen::MatrixXd ExpOf(const Eigen::MatrixXd& m, double t);

// Dense spectra of the reference matrices, values only. Each Eigen solver is instantiated
// once, here, rather than in every test file that needs it (most of those files' build time).
std::vector<std::complex<double>> Eigenvalues(const Eigen::MatrixXd& m);   // EigenSolver
std::vector<std::complex<double>> Eigenvalues(const Eigen::MatrixXcd& m);  // ComplexEigenSolver
Eigen::VectorXd SymmetricEigenvalues(const Eigen::MatrixXd& m);            // SelfAdjointEigenSolver
double SmallestSingularValue(const Eigen::MatrixXcd& m);                   // BDCSVD

// The ring's unstable poles from the dense eigenvalues of ReferenceSystemMatrix (topology
// circular): those with Re > 0, the mean motion's double eigenvalue at 0 left out. -1 where
// the dense spectrum cannot decide: another eigenvalue with |Re| < 1e-7 (below its rounding).
std::int64_t DenseRingUnstableCount(const PlatoonParams& params);

struct Samples {
  std::vector<double> t;
  std::vector<std::vector<double>> z;  // z[k][i]: z_i at t[k] (leader from the scenario)
  std::vector<std::vector<double>> v;
  SimulationResult result;
};

// Runs the library simulator and records z and z' of every vehicle at `times`.
Samples Sample(const PlatoonParams& params, const Scenario& scenario, const SampleGrid& times,
               const SolverOptions& options);

// Records the full state (all blocks, DenseStep::StateAt) at given times.
class FullStateRecorder : public StepObserver {
 public:
  explicit FullStateRecorder(std::vector<double> times) : times_(std::move(times)) {}
  void OnStep(const DenseStep& step) override {
    while (next_ < times_.size() && times_[next_] <= step.t1()) {
      states.emplace_back();
      step.StateAt(times_[next_++], states.back());
    }
  }
  std::vector<std::vector<double>> states;

 private:
  std::vector<double> times_;
  std::size_t next_ = 0;
};

// Simulate() with default solver options but `integrator`, observing nothing.
SimulationResult SimulateWith(const PlatoonParams& params, const Scenario& scenario, double t_end,
                              Integrator integrator);

// Per-vehicle parameters drawn uniformly around the scalars of `params` (factor in
// [1 - spread, 1 + spread], rho clipped to [0, 1]) with a fixed seed, shifted by the
// environment variable PLATOON_TEST_SEED_OFFSET when set (more draws than the fixed ones:
// PLATOON_TEST_SEED_OFFSET=1000 build/tests/platoon_tests --gtest_filter='*Expm*').
// `fields` picks what is drawn, one of the three kinds of per-vehicle rows of the kernels
// (Coupling::RowKind): every field, the gains alone, or the gains and the friction.
enum class Spread { kAll, kGains, kGainsAndFriction };
PlatoonParams Heterogeneous(PlatoonParams params, unsigned seed, double spread = 0.3,
                            Spread fields = Spread::kAll);

// PLATOON_TEST_SEED_OFFSET, or 0 when it is unset: added to the fixed seeds of randomized tests.
unsigned SeedOffset();

// The moments M_k = S''(t_k) of the natural cubic spline through the samples (M_0 = M_K = 0),
// from a dense solve of the spline's equations written out here, h_{k-1} M_{k-1} + 2 (h_{k-1} +
// h_k) M_k + h_k M_{k+1} = 6 (slope_k - slope_{k-1}), independently of the library's tridiagonal
// solve (model/leader_spline.h).
std::vector<double> NaturalSplineMoments(const std::vector<PositionSample>& samples);

// The message of the std::invalid_argument that f() throws, or "(no error)".
std::string ErrorOf(const std::function<void()>& f);

// The keys of a JSON object (for checking a command's documented --json keys).
std::set<std::string> JsonKeys(const nlohmann::json& j);

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the built `platoon` executable with `args` (shell-quoted here).
CliRun RunCli(const std::vector<std::string>& args);

// Starts the built `platoon` with `args` (stdin, stdout and stderr on /dev/null), sends it
// `signal` after `delay_ms` milliseconds and waits. Returns its exit status, or 128 + the signal
// number when a signal ended it.
int RunCliSignalled(const std::vector<std::string>& args, int delay_ms, int signal);

// A fresh directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// The whole content of a file (empty when it cannot be read).
std::string Slurp(const std::string& path);

// Reads a CSV file into a header and rows of doubles (empty cells are NaN).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};
Csv ReadCsv(const std::string& path);
Csv ParseCsv(const std::string& text);

// Matches two multisets of complex numbers: each entry of `expected`, largest modulus first,
// takes the nearest unused entry of `actual`. Returns |expected[i] - match| in the order of
// `expected`; all +inf when the sizes differ.
std::vector<double> MatchedDistances(const std::vector<std::complex<double>>& expected,
                                     const std::vector<std::complex<double>>& actual);

// Laplace transforms of every vehicle's position Z_0..Z_N from the dense state-space model
// x' = A x + B u with A = ReferenceSystemMatrix(params): G(s) = C (sI - A)^{-1} B. Input: the
// leader's position (path; Z_0 = 1, whose derivatives s, s^2 drive the followers' rows) when
// `disturbance_vehicle` < 0, else the force d_J on vehicle J, which enters the last
// derivative's equation as d_J (order 2) or d_J' = s D_J (order 3, through the integrator).
class ReferenceTransfer {
 public:
  ReferenceTransfer(const PlatoonParams& params, int disturbance_vehicle);
  // Eigen's LU with partial pivoting of s I - A: O(n^3) per s, the most accurate.
  Eigen::VectorXcd Positions(std::complex<double> s) const;
  // Through the complex Schur form A = U T U^* computed once (unitary, backward stable): one
  // O(n^2) triangular solve per s, for fine frequency grids. Accurate normwise.
  Eigen::VectorXcd PositionsFast(std::complex<double> s) const;

 private:
  Eigen::VectorXcd Rhs(std::complex<double> s) const;
  Eigen::VectorXcd ToPositions(const Eigen::VectorXcd& x) const;
  int m_ = 0, order_ = 3, disturbance_ = -1;
  Eigen::MatrixXcd a_, u_, t_;
  Eigen::MatrixXcd drive_;  // leader input: columns multiplying 1, s, s^2
};

}  // namespace platoon::testing

namespace platoon::testing {

// The model family (model/family.h) built here from its defining equations, independently of
// the library's FamilyModel: absolute positions x_i with the standstill gap d as a constant
// state, each vehicle's own states (x, v, c) for the paper plant, (x, v, al) for the lag plant,
// (x, v, unused) for order 2, and U with feedforward; the leader (x_0, v_0, a_0) with a_0' = 0.
// State layout: vehicle i's states at stride() i + k, then the constant 1 last.
struct FamilyReference {
  explicit FamilyReference(const PlatoonParams& params, double spacing = 0.0);
  int stride() const { return stride_; }
  Eigen::Index size() const { return a.rows(); }
  Eigen::Index index(std::int64_t i, int k) const { return stride_ * i + k; }
  // The state at t = 0 for the scenario: the leader step at rest with gaps d (U_1 = v / h with
  // feedforward), or the profile's uniform motion at v(0) with gaps d + h v(0).
  Eigen::VectorXd InitialState(const Scenario& scenario) const;
  // z_i = x_i + i d of every vehicle at t for the scenario (leader step or profile): exp(A dt)
  // segment by segment, with a_0 set to the profile's slope at each profile point.
  std::vector<double> Positions(const Scenario& scenario, double t) const;
  // Z_i / Z_0 for the followers 1..N by a dense solve of (sI - A_f) X = (B_x + s B_v + s^2 B_a)
  // over the followers' states.
  std::vector<std::complex<double>> Transfer(std::complex<double> s) const;

  PlatoonParams params;
  double d = 0.0;
  int stride_ = 3;
  Eigen::MatrixXd a;
};

// Members of the family at N = 6..7 that cover every option: each plant, headway, look-ahead
// 2 and 3 with and without weights, leader coupling, feedforward, per-vehicle tau, order 2 and
// the acc preset.
struct FamilyCase {
  const char* name;
  PlatoonParams params;
};
std::vector<FamilyCase> FamilyCases();

}  // namespace platoon::testing
