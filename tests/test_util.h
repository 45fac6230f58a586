#pragma once
// Helpers shared by the tests: independent reference solutions, running the CLI, temp dirs.

#include <Eigen/Dense>

#include <complex>
#include <filesystem>
#include <string>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/simulator.h"

namespace platoon::testing {

// exp(M t) y0 with Eigen's matrix exponential (Pade with scaling and squaring), where M is
// assembled here from the paper's Laplacians independently of the library's SystemMatrix.
Eigen::VectorXd ExpmSolution(const PlatoonParams& params, const Eigen::VectorXd& y0, double t);

// The dense system matrix of eq. overallSystemPath / overallSystemCircle, built in the test
// (per-vehicle parameters included: row i uses vehicle i's gains, friction and asymmetries).
Eigen::MatrixXd ReferenceSystemMatrix(const PlatoonParams& params);

struct Samples {
  std::vector<double> t;
  std::vector<std::vector<double>> z;  // z[k][i]: z_i at t[k] (leader from the scenario)
  std::vector<std::vector<double>> v;
  SimulationResult result;
};

// Runs the library simulator and records z and z' of every vehicle at `times`.
Samples Sample(const PlatoonParams& params, const Scenario& scenario,
               const std::vector<double>& times, const SolverOptions& options);

// Simulate() with default solver options but `integrator`, observing nothing.
SimulationResult SimulateWith(const PlatoonParams& params, const Scenario& scenario, double t_end,
                              Integrator integrator);

// Per-vehicle parameters drawn uniformly around the scalars of `params` (factor in
// [1 - spread, 1 + spread], rho clipped to [0, 1]) with a fixed seed.
PlatoonParams Heterogeneous(PlatoonParams params, unsigned seed, double spread = 0.3);

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the built `platoon` executable with `args` (shell-quoted here).
CliRun RunCli(const std::vector<std::string>& args);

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

}  // namespace platoon::testing
