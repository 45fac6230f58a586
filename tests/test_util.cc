#include "test_util.h"

#include "platoon/model/presets.h"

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
  // Divide and conquer (singular values only): a few tenths of a second at size 600.
  return Eigen::BDCSVD<Eigen::MatrixXcd>(m).singularValues().minCoeff();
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

std::int64_t DenseRingUnstableCount(const PlatoonParams& params) {
  std::vector<std::complex<double>> ev = Eigenvalues(ReferenceSystemMatrix(params));
  std::sort(ev.begin(), ev.end(), [](const std::complex<double>& a,
                                     const std::complex<double>& b) {
    return std::abs(a) < std::abs(b);
  });
  if (ev.size() < 2 || std::abs(ev[1]) > 1e-7) return -1;  // no double eigenvalue at 0
  std::int64_t count = 0;
  for (std::size_t i = 2; i < ev.size(); ++i) {
    if (std::abs(ev[i].real()) < 1e-7) return -1;
    count += ev[i].real() > 0 ? 1 : 0;
  }
  return count;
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

namespace platoon::testing {

static PlatoonParams SmallFamilyMember(Plant plant, double h, int r, double w, bool ff) {
  PlatoonParams p;
  p.n = 7;
  p.plant = plant;
  p.tau = 0.3;
  p.friction = 2.0;
  p.gx = plant == Plant::kLag ? 0.8 : 6.2;
  p.gv = plant == Plant::kLag ? 1.4 : 10.0;
  p.rho_x = 0.3;
  p.rho_v = 0.2;
  p.headway = h;
  p.look_ahead = r;
  p.leader_coupling = w;
  p.feedforward = ff;
  return p;
}

std::vector<FamilyCase> FamilyCases() {
  std::vector<FamilyCase> c = {
      {"paper_headway", SmallFamilyMember(Plant::kPaper, 0.7, 1, 0.0, false)},
      {"paper_lookahead2", SmallFamilyMember(Plant::kPaper, 0.0, 2, 0.0, false)},
      {"lag", SmallFamilyMember(Plant::kLag, 0.0, 1, 0.0, false)},
      {"lag_headway_lookahead3", SmallFamilyMember(Plant::kLag, 0.9, 3, 0.0, false)},
      {"lag_leader_coupling", SmallFamilyMember(Plant::kLag, 0.6, 2, 0.3, false)},
      {"cacc", SmallFamilyMember(Plant::kLag, 0.5, 1, 0.0, true)},
      {"cacc_lookahead2_bidirectional", SmallFamilyMember(Plant::kLag, 0.8, 2, 0.2, true)},
  };
  PlatoonParams weights = SmallFamilyMember(Plant::kLag, 0.7, 3, 0.0, false);
  weights.look_ahead_weights = {1.0, 0.5, 0.25};
  c.push_back({"lag_weights", weights});
  PlatoonParams taus = SmallFamilyMember(Plant::kLag, 0.5, 1, 0.0, true);
  taus.per_vehicle.tau = {0.1, 0.2, 0.3, 0.15, 0.25, 0.35, 0.12};
  c.push_back({"cacc_per_vehicle_tau", taus});
  PlatoonParams second = SmallFamilyMember(Plant::kPaper, 0.0, 2, 0.1, false);
  second.order = 2;
  second.gx = 1.0;
  second.gv = 2.0;
  c.push_back({"order2_lookahead2", second});
  PlatoonParams acc;
  ApplyPreset(Preset::kAcc, acc);
  acc.n = 6;
  c.push_back({"preset_acc", acc});
  return c;
}

Eigen::MatrixXd ExpOf(const Eigen::MatrixXd& m, double t) { return (m * t).exp(); }

FamilyReference::FamilyReference(const PlatoonParams& p, double spacing)
    : params(p), d(spacing), stride_(3 + (p.feedforward ? 1 : 0)) {
  const std::int64_t n = p.n;
  const Eigen::Index size = stride_ * (n + 1) + 1;
  const Eigen::Index one = size - 1;
  a = Eigen::MatrixXd::Zero(size, size);
  using Row = Eigen::RowVectorXd;
  const auto unit = [&](Eigen::Index k) {
    Row r = Row::Zero(size);
    r(k) = 1.0;
    return r;
  };
  const auto X = [&](std::int64_t j) { return unit(index(j, 0)); };
  const auto V = [&](std::int64_t j) { return unit(index(j, 1)); };
  // The vehicle's own acceleration: -a v + c (paper), al (lag); the leader's a_0.
  const auto Acc = [&](std::int64_t j) -> Row {
    if (j == 0) return unit(index(0, 2));
    const VehicleParams v = p.Vehicle(j);
    if (p.plant == Plant::kLag) return unit(index(j, 2));
    return -v.friction * V(j) + unit(index(j, 2));
  };
  const Row One = unit(one);
  const double h = p.headway;
  // Leader: x_0' = v_0, v_0' = a_0, a_0' = 0.
  a(index(0, 0), index(0, 1)) = 1.0;
  a(index(0, 1), index(0, 2)) = 1.0;
  for (std::int64_t i = 1; i <= n; ++i) {
    const VehicleParams v = p.Vehicle(i);
    const auto g = [&](std::int64_t k) { return Row(X(i - k) - X(i) - k * d * One - k * h * V(i)); };
    const auto r = [&](std::int64_t k) { return Row(V(i - k) - V(i) - k * h * Acc(i)); };
    Row fb = Row::Zero(size);
    const double cx = i < n ? 1.0 - v.rho_x : 1.0, cv = i < n ? 1.0 - v.rho_v : 1.0;
    for (std::int64_t k = 1; k <= std::min<std::int64_t>(p.look_ahead, i); ++k) {
      const double w = p.look_ahead_weights.empty() ? 1.0 : p.look_ahead_weights[k - 1];
      fb += w * (v.gx * cx * g(k) + v.gv * cv * r(k));
    }
    if (i < n) {
      const Row rear_g = X(i) - X(i + 1) - d * One - h * V(i + 1);
      const Row rear_r = V(i) - V(i + 1) - h * Acc(i + 1);
      fb -= v.gx * v.rho_x * rear_g + v.gv * v.rho_v * rear_r;
    }
    fb += p.leader_coupling * (v.gx * g(i) + v.gv * r(i));
    Row u = fb;
    if (p.feedforward) {
      const Row f = i == 1 ? Acc(0) : unit(index(i - 1, 3));
      a.row(index(i, 3)) = (-unit(index(i, 3)) + fb + f) / h;
      u = unit(index(i, 3));
    }
    a(index(i, 0), index(i, 1)) = 1.0;
    if (p.order == 2) {
      a.row(index(i, 1)) = u;
    } else if (p.plant == Plant::kLag) {
      a(index(i, 1), index(i, 2)) = 1.0;
      a.row(index(i, 2)) = (-unit(index(i, 2)) + u) / v.tau;
    } else {
      a(index(i, 1), index(i, 1)) = -v.friction;
      a(index(i, 1), index(i, 2)) = 1.0;
      a.row(index(i, 2)) = u;
    }
  }
}

Eigen::VectorXd FamilyReference::InitialState(const Scenario& scenario) const {
  const std::int64_t n = params.n;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(size());
  y(size() - 1) = 1.0;
  const double v0 = scenario.Leader(0.0).v;
  if (scenario.kind == ScenarioKind::kProfile) {
    // Uniform motion at v(0) with gaps d + h v(0); the paper plant's c_i = a_i v(0).
    for (std::int64_t i = 0; i <= n; ++i) {
      y(index(i, 0)) = -static_cast<double>(i) * (d + params.headway * v0);
      y(index(i, 1)) = v0;
      if (i >= 1 && params.order == 3 && params.plant == Plant::kPaper) {
        y(index(i, 2)) = params.Vehicle(i).friction * v0;
      }
    }
  } else {
    // Leader step: at rest with gaps d, then v_0 = v; F_0 = v delta(t) makes U_1 = v / h.
    for (std::int64_t i = 0; i <= n; ++i) y(index(i, 0)) = -static_cast<double>(i) * d;
    y(index(0, 1)) = scenario.leader_velocity;
    if (params.feedforward) y(index(1, 3)) = scenario.leader_velocity / params.headway;
  }
  y(index(0, 2)) = scenario.Leader(0.0).a;
  return y;
}

std::vector<double> FamilyReference::Positions(const Scenario& scenario, double t) const {
  const std::int64_t n = params.n;
  Eigen::VectorXd y = InitialState(scenario);
  std::vector<double> breaks;
  if (scenario.kind == ScenarioKind::kProfile) {
    for (const ProfilePoint& q : scenario.profile) {
      if (q.t > 0 && q.t < t) breaks.push_back(q.t);
    }
  }
  breaks.push_back(t);
  double now = 0.0;
  for (double b : breaks) {
    y(index(0, 2)) = scenario.Leader(now).a;
    y = (a * (b - now)).exp() * y;
    now = b;
  }
  std::vector<double> z(static_cast<std::size_t>(n + 1));
  for (std::int64_t i = 0; i <= n; ++i) z[i] = y(index(i, 0)) + static_cast<double>(i) * d;
  return z;
}

std::vector<std::complex<double>> FamilyReference::Transfer(std::complex<double> s) const {
  const std::int64_t n = params.n;
  const Eigen::Index f = stride_ * n;  // the followers' states, stride_ .. stride_ (n + 1) - 1
  const Eigen::MatrixXcd af = a.block(stride_, stride_, f, f).cast<std::complex<double>>();
  Eigen::VectorXcd b = a.block(stride_, index(0, 0), f, 1).cast<std::complex<double>>() +
                       s * a.block(stride_, index(0, 1), f, 1).cast<std::complex<double>>() +
                       s * s * a.block(stride_, index(0, 2), f, 1).cast<std::complex<double>>();
  const Eigen::MatrixXcd m = s * Eigen::MatrixXcd::Identity(f, f) - af;
  const Eigen::VectorXcd x = m.partialPivLu().solve(b);
  std::vector<std::complex<double>> out(static_cast<std::size_t>(n));
  for (std::int64_t i = 1; i <= n; ++i) out[i - 1] = x(stride_ * (i - 1));
  return out;
}

std::vector<double> NaturalSplineMoments(const std::vector<PositionSample>& s) {
  const auto n = static_cast<Eigen::Index>(s.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  a(0, 0) = a(n - 1, n - 1) = 1.0;  // M_0 = M_K = 0
  for (Eigen::Index k = 1; k + 1 < n; ++k) {
    const double h0 = s[k].t - s[k - 1].t, h1 = s[k + 1].t - s[k].t;
    a(k, k - 1) = h0;
    a(k, k) = 2.0 * (h0 + h1);
    a(k, k + 1) = h1;
    b(k) = 6.0 * ((s[k + 1].x - s[k].x) / h1 - (s[k].x - s[k - 1].x) / h0);
  }
  const Eigen::VectorXd m = a.fullPivLu().solve(b);
  return {m.data(), m.data() + n};
}

}  // namespace platoon::testing
