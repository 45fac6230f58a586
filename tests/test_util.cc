#include "test_util.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>

namespace platoon::testing {

std::vector<std::complex<double>> Eigenvalues(const Eigen::MatrixXd& m) {
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(m, false);
  return {solver.eigenvalues().begin(), solver.eigenvalues().end()};
}

std::vector<std::complex<double>> Eigenvalues(const Eigen::MatrixXcd& m) {
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> solver(m, false);
  return {solver.eigenvalues().begin(), solver.eigenvalues().end()};
}

Eigen::VectorXd SymmetricEigenvalues(const Eigen::MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m, Eigen::EigenvaluesOnly).eigenvalues();
}

double SmallestSingularValue(const Eigen::MatrixXcd& m) {
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(m).singularValues().minCoeff();
}

Eigen::MatrixXd ReferenceSystemMatrix(const PlatoonParams& p) {
  const int m = static_cast<int>(p.n) + 1;
  // Vehicle i's value: its per-vehicle entry (followers 1..N) where given, else the scalar.
  const auto value = [&](const std::vector<double>& values, double scalar, int i) {
    return i >= 1 && !values.empty() ? values[static_cast<std::size_t>(i - 1)] : scalar;
  };
  // Row i of gain_i * L(rho_i), the paper's Laplacian rows of eqs. lx, lv, lxc.
  const auto coupling = [&](const std::vector<double>& gains, double gain,
                            const std::vector<double>& rhos, double rho) {
    Eigen::MatrixXd l = Eigen::MatrixXd::Zero(m, m);
    for (int i = 0; i < m; ++i) {
      const double g = value(gains, gain, i), r = value(rhos, rho, i);
      const int prev = i - 1;
      const int next = i + 1;
      if (p.topology == Topology::kCircular) {
        l(i, i) = g;
        l(i, (prev + m) % m) += -g * (1 - r);
        l(i, next % m) += -g * r;
      } else if (i == 0) {
        continue;  // the leader listens to nobody
      } else if (i == m - 1) {
        l(i, prev) = -g;  // regular boundary condition
        l(i, i) = g;
      } else {
        l(i, prev) = -g * (1 - r);
        l(i, i) = g;
        l(i, next) = -g * r;
      }
      if (p.topology == Topology::kPath && i > 0) {  // W (z_i - z_0)
        l(i, i) += g * p.leader_coupling;
        l(i, 0) -= g * p.leader_coupling;
      }
    }
    return l;
  };
  const VehicleArrays& a = p.per_vehicle;
  const int k = p.order;
  Eigen::MatrixXd sys = Eigen::MatrixXd::Zero(k * m, k * m);
  for (int b = 0; b + 1 < k; ++b) sys.block(b * m, (b + 1) * m, m, m).setIdentity();
  sys.block((k - 1) * m, 0, m, m) = -coupling(a.gx, p.gx, a.rho_x, p.rho_x);
  sys.block((k - 1) * m, m, m, m) = -coupling(a.gv, p.gv, a.rho_v, p.rho_v);
  if (k == 3) {
    for (int i = 0; i < m; ++i) sys(2 * m + i, 2 * m + i) = -value(a.friction, p.friction, i);
  }
  return sys;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

std::set<std::string> JsonKeys(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  return keys;
}

PlatoonParams Heterogeneous(PlatoonParams params, unsigned seed, double spread, Spread fields) {
  // PLATOON_TEST_SEED_OFFSET shifts every seed, for runs beyond the fixed draws; unset, 0.
  std::mt19937_64 rng(seed + SeedOffset());
  std::uniform_real_distribution<double> factor(1.0 - spread, 1.0 + spread);
  const auto draw = [&](double nominal, bool clip) {
    std::vector<double> v(static_cast<std::size_t>(params.n));
    for (double& x : v)
      x = clip ? std::clamp(nominal * factor(rng), 0.0, 1.0) : nominal * factor(rng);
    return v;
  };
  // Drawn in the same order whatever `fields` is, so each kind keeps the same gains.
  params.per_vehicle.friction = draw(params.friction, false);
  params.per_vehicle.gx = draw(params.gx, false);
  params.per_vehicle.gv = draw(params.gv, false);
  params.per_vehicle.rho_x = draw(params.rho_x, true);
  params.per_vehicle.rho_v = draw(params.rho_v, true);
  if (fields != Spread::kAll) {
    params.per_vehicle.rho_x.clear();
    params.per_vehicle.rho_v.clear();
  }
  if (fields == Spread::kGains) params.per_vehicle.friction.clear();
  return params;
}

unsigned SeedOffset() {
  const char* offset = std::getenv("PLATOON_TEST_SEED_OFFSET");
  return offset ? static_cast<unsigned>(std::strtoul(offset, nullptr, 10)) : 0u;
}

namespace {

template <typename Scalar>
Eigen::VectorXd ReferenceStateIn(const PlatoonParams& params, const Scenario& scenario, double t) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Matrix base = ReferenceSystemMatrix(params).cast<Scalar>();
  const std::vector<double> y0 = scenario.InitialState(params);
  const Vector start = Eigen::Map<const Eigen::VectorXd>(y0.data(), base.rows()).cast<Scalar>();
  if (params.topology == Topology::kCircular) {
    return ((base * Scalar(t)).exp() * start).template cast<double>();
  }
  const Eigen::Index m = params.vehicles();
  const Eigen::Index size = params.order == 3 ? base.rows() : base.rows() + 1;
  const Eigen::Index accel = 2 * m;  // z_0'' (order 3) or c (order 2)
  Matrix sys = Matrix::Zero(size, size);
  sys.topLeftCorner(base.rows(), base.cols()) = base;
  if (params.order == 3) {
    sys.row(2 * m).setZero();
  } else {
    sys.row(m).setZero();
    sys(m, accel) = Scalar(1);
  }
  Vector y = Vector::Zero(size);
  y.head(base.rows()) = start;
  std::vector<double> breaks = {0.0};
  if (scenario.kind == ScenarioKind::kProfile) {
    for (const ProfilePoint& point : scenario.profile) {
      if (point.t > 0.0 && point.t < t) breaks.push_back(point.t);
    }
  }
  breaks.push_back(t);
  for (std::size_t k = 1; k < breaks.size(); ++k) {
    y[accel] = Scalar(scenario.Leader(breaks[k - 1]).a);
    y = (sys * Scalar(breaks[k] - breaks[k - 1])).exp() * y;
  }
  return y.head(base.rows()).template cast<double>();
}

}  // namespace

Eigen::VectorXd ReferenceState(const PlatoonParams& params, const Scenario& scenario, double t,
                               bool extended) {
  return extended ? ReferenceStateIn<long double>(params, scenario, t)
                  : ReferenceStateIn<double>(params, scenario, t);
}

Eigen::VectorXd ExpmSolution(const PlatoonParams& params, const Eigen::VectorXd& y0, double t) {
  const Eigen::MatrixXd mt = ReferenceSystemMatrix(params) * t;
  return mt.exp() * y0;
}

Samples Sample(const PlatoonParams& params, const Scenario& scenario, const SampleGrid& times,
               const SolverOptions& options) {
  Samples s;
  Sampler sampler(params, scenario, times, [&](const StateView& state) {
    s.t.push_back(state.t());
    std::vector<double> z, v;
    for (std::int64_t i = 0; i <= params.n; ++i) {
      z.push_back(state.z(i));
      v.push_back(state.v(i));
    }
    s.z.push_back(std::move(z));
    s.v.push_back(std::move(v));
  });
  s.result = Simulate(params, scenario, times.back(), options, sampler);
  return s;
}

namespace {

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SimulationResult SimulateWith(const PlatoonParams& params, const Scenario& scenario, double t_end,
                              Integrator integrator) {
  SolverOptions options;
  options.integrator = integrator;
  NullObserver null;
  return Simulate(params, scenario, t_end, options, null);
}

CliRun RunCli(const std::vector<std::string>& args) {
  TempDir dir;
  std::string cmd = ShellQuote(PLATOON_CLI_PATH);
  for (const std::string& a : args) cmd.append(" ").append(ShellQuote(a));
  cmd.append(" >").append(ShellQuote(dir.file("stdout")));
  cmd.append(" 2>").append(ShellQuote(dir.file("stderr"))).append(" </dev/null");
  const int status = std::system(cmd.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = Slurp(dir.file("stdout"));
  run.err = Slurp(dir.file("stderr"));
  return run;
}

int RunCliSignalled(const std::vector<std::string>& args, int delay_ms, int signal) {
  std::vector<std::string> argv_text = {PLATOON_CLI_PATH};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  ::kill(pid, signal);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TempDir::TempDir() {
  static std::mt19937_64 rng(20161);
  do {
    path_ = std::filesystem::temp_directory_path() /
            ("platoon-test-" + std::to_string(::getpid()) + "-" + std::to_string(rng()));
  } while (std::filesystem::exists(path_));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

Csv ParseCsv(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (first) {
      csv.header = cells;
      first = false;
      continue;
    }
    std::vector<double> row;
    // An empty cell is a missing value.
    for (const std::string& c : cells) {
      row.push_back(c.empty() ? std::numeric_limits<double>::quiet_NaN()
                              : std::strtod(c.c_str(), nullptr));
    }
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

Csv ReadCsv(const std::string& path) { return ParseCsv(Slurp(path)); }

std::vector<double> MatchedDistances(const std::vector<std::complex<double>>& expected,
                                     const std::vector<std::complex<double>>& actual) {
  std::vector<double> dist(expected.size(), std::numeric_limits<double>::infinity());
  if (expected.size() != actual.size()) return dist;
  std::vector<std::size_t> order(expected.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    return std::abs(expected[i]) > std::abs(expected[j]);
  });
  std::vector<bool> used(actual.size(), false);
  for (std::size_t i : order) {
    std::size_t best = actual.size();
    for (std::size_t j = 0; j < actual.size(); ++j) {
      if (used[j]) continue;
      if (best == actual.size() ||
          std::abs(actual[j] - expected[i]) < std::abs(actual[best] - expected[i])) {
        best = j;
      }
    }
    used[best] = true;
    dist[i] = std::abs(actual[best] - expected[i]);
  }
  return dist;
}

ReferenceTransfer::ReferenceTransfer(const PlatoonParams& params, int disturbance_vehicle)
    : m_(static_cast<int>(params.n) + 1), order_(params.order), disturbance_(disturbance_vehicle) {
  const Eigen::MatrixXcd a = ReferenceSystemMatrix(params).cast<std::complex<double>>();
  a_ = a;
  if (disturbance_ < 0) {
    // The followers' states, driven by the leader's (Z_0, s Z_0, s^2 Z_0) with Z_0 = 1.
    std::vector<int> followers, leader;
    for (int b = 0; b < order_; ++b) {
      leader.push_back(b * m_);
      for (int i = 1; i < m_; ++i) followers.push_back(b * m_ + i);
    }
    a_ = a(followers, followers);
    drive_ = a(followers, leader);
  }
  const Eigen::ComplexSchur<Eigen::MatrixXcd> schur(a_);
  u_ = schur.matrixU();
  t_ = schur.matrixT();
}

Eigen::VectorXcd ReferenceTransfer::Rhs(std::complex<double> s) const {
  Eigen::VectorXcd b = Eigen::VectorXcd::Zero(a_.rows());
  if (disturbance_ < 0) {
    for (int k = 0; k < order_; ++k) b += drive_.col(k) * std::pow(s, k);
  } else {
    b((order_ - 1) * m_ + disturbance_) = order_ == 3 ? s : std::complex<double>(1.0);
  }
  return b;
}

Eigen::VectorXcd ReferenceTransfer::ToPositions(const Eigen::VectorXcd& x) const {
  Eigen::VectorXcd z(m_);
  if (disturbance_ < 0) {
    z(0) = 1.0;
    for (int i = 1; i < m_; ++i) z(i) = x(i - 1);
  } else {
    z = x.head(m_);
  }
  return z;
}

Eigen::VectorXcd ReferenceTransfer::Positions(std::complex<double> s) const {
  const Eigen::MatrixXcd lhs = s * Eigen::MatrixXcd::Identity(a_.rows(), a_.cols()) - a_;
  return ToPositions(lhs.partialPivLu().solve(Rhs(s)));
}

Eigen::VectorXcd ReferenceTransfer::PositionsFast(std::complex<double> s) const {
  // (s I - T) y = U^* b, back substitution by columns of T.
  Eigen::VectorXcd y = u_.adjoint() * Rhs(s);
  const Eigen::Index n = y.size();
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    y(j) /= s - t_(j, j);
    y.head(j) += t_.col(j).head(j) * y(j);
  }
  return ToPositions(u_ * y);
}

}  // namespace platoon::testing
