#include "platoon/simulation/delay_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <vector>

#include "platoon/analysis/family_transfer.h"
#include "platoon/model/presets.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

// ---------------------------------------------------------------------------------------------
// The independent truth: issue 24's delayed family written out for look-ahead 1, no leader
// coupling, per follower i = 1..N with state (z_i, v_i, a_i[, U_i]):
//   g_i  = z_{i-1}(t - ths) - z_i - h v_i,        r_i  = v_{i-1}(t - ths) - v_i - h a_i
//   g'_i = z_i - z_{i+1}(t - ths) - h v_{i+1}(t - ths)
//   r'_i = v_i - v_{i+1}(t - ths) - h a_{i+1}(t - ths)
//   fb_i = gx c_x g_i + gv c_v r_i - [i < N] (gx rho_x g'_i + gv rho_v r'_i),
//          c = 1 - rho (i < N), 1 (i = N)
//   no feedforward: U_i = fb_i, the plant receives fb_i(t - phi) (its own states at t - phi,
//     the others' at t - phi - ths);
//   feedforward: h U_i' = -U_i + fb_i + F_{i-1}(t - thc), F_0 the leader's acceleration,
//     F_j = U_j; the plant receives U_i(t - phi).
//   plant paper: a_i' = -fr a_i + U_i(t - phi); lag: a_i' = (-a_i + U_i(t - phi)) / tau.
// Before t = 0: z_i(s) = z_i(0) + v_i(0) s, v_i(0), a = U = 0; the leader analytic.
// Solved by classical RK4 on a fixed grid H with every delay and breakpoint on the grid; the
// history at grid points, between them the cubic Hermite interpolant of the states and
// derivatives (left and right values kept apart where a state jumps).
// H = 0.005 and 0.0025 s.
struct Ref {
  PlatoonParams p;
  Scenario sc;
  int nb = 0;  // blocks per follower
  std::int64_t n = 0;
  double H = 0.0;
  std::vector<std::vector<double>> yl, yr, fl, fr;  // per grid point: left/right state, derivative
  std::vector<double> y0;                           // at t = 0 (right)

  double Ths(std::int64_t i) const { return p.Vehicle(i).sensing_delay; }
  double Thc(std::int64_t i) const { return p.Vehicle(i).comm_delay; }
  double Phi(std::int64_t i) const { return p.Vehicle(i).actuation_delay; }

  // The leader's left limit at s for the stages after a step's start.
  LeaderState LeaderAt(double s, bool left) const {
    return sc.Leader(left ? std::nextafter(s, -HUGE_VAL) : s);
  }
  // Follower quantity b (0 z, 1 v, 2 a, 3 U) of vehicle i at s from the history or the
  // stage state `y` when s is the stage time `t`.
  double Get(std::int64_t i, int b, double s, double t, const std::vector<double>& y,
             bool left) const {
    if (i == 0) {
      const LeaderState l = LeaderAt(s, left);
      return b == 0 ? l.z : b == 1 ? l.v : l.a;
    }
    const auto idx = static_cast<std::size_t>((i - 1) * nb + b);
    if (s == t) return y[idx];
    if (s < 0 || (s == 0 && left)) {
      if (b == 0) return y0[static_cast<std::size_t>((i - 1) * nb)] + y0[idx + 1] * s;
      if (b == 1) return y0[idx];
      return 0.0;
    }
    const double k = s / H;
    const double kr = std::round(k);
    if (std::abs(k - kr) < 1e-7) {
      const auto g = static_cast<std::size_t>(kr);
      return left ? yl[g][idx] : yr[g][idx];
    }
    const auto g = static_cast<std::size_t>(std::floor(k));
    const double th = k - static_cast<double>(g);
    const double h00 = (1 + 2 * th) * (1 - th) * (1 - th), h10 = th * (1 - th) * (1 - th);
    const double h01 = th * th * (3 - 2 * th), h11 = th * th * (th - 1);
    return h00 * yr[g][idx] + h10 * H * fr[g][idx] + h01 * yl[g + 1][idx] +
           h11 * H * fl[g + 1][idx];
  }
  // fb_i at time tt (its own states at tt, the others' at tt - ths).
  double Fb(std::int64_t i, double tt, double t, const std::vector<double>& y, bool left) const {
    const VehicleParams v = p.Vehicle(i);
    const double h = p.headway, s = tt - Ths(i);
    const bool tail = i == n;
    const double cx = tail ? 1.0 : 1.0 - v.rho_x, cv = tail ? 1.0 : 1.0 - v.rho_v;
    const double zi = Get(i, 0, tt, t, y, left), vi = Get(i, 1, tt, t, y, left);
    const double ai = Get(i, 2, tt, t, y, left);
    const double g = Get(i - 1, 0, s, t, y, left) - zi - h * vi;
    const double r = Get(i - 1, 1, s, t, y, left) - vi - h * ai;
    double fb = v.gx * cx * g + v.gv * cv * r;
    if (!tail) {
      const double gr = zi - Get(i + 1, 0, s, t, y, left) - h * Get(i + 1, 1, s, t, y, left);
      const double rr = vi - Get(i + 1, 1, s, t, y, left) - h * Get(i + 1, 2, s, t, y, left);
      fb -= v.gx * v.rho_x * gr + v.gv * v.rho_v * rr;
    }
    return fb;
  }
  void Rhs(double t, const std::vector<double>& y, std::vector<double>& f, bool left) const {
    for (std::int64_t i = 1; i <= n; ++i) {
      const VehicleParams v = p.Vehicle(i);
      const auto o = static_cast<std::size_t>((i - 1) * nb);
      f[o] = y[o + 1];
      f[o + 1] = y[o + 2];
      double u;  // what the plant receives
      if (p.feedforward) {
        u = Get(i, 3, t - Phi(i), t, y, left);
        const double s = t - Thc(i);
        const double feed = i == 1 ? LeaderAt(s, left).a : Get(i - 1, 3, s, t, y, left);
        f[o + 3] = (-y[o + 3] + Fb(i, t, t, y, left) + feed) / p.headway;
      } else {
        u = Fb(i, t - Phi(i), t, y, left);
      }
      f[o + 2] = p.plant == Plant::kLag ? (-y[o + 2] + u) / v.tau : -v.friction * y[o + 2] + u;
    }
  }

  // Runs to t_end; `jump_time`/`jump` (U_1 by the leader step's impulse at thc_1).
  void Run(double t_end) {
    n = p.n;
    nb = p.feedforward ? 4 : 3;
    const auto size = static_cast<std::size_t>(n * nb);
    const std::vector<double> user = sc.InitialState(p);
    const std::int64_t m = p.vehicles();
    y0.assign(size, 0.0);
    for (std::int64_t i = 1; i <= n; ++i) {
      for (int b = 0; b < nb; ++b) {
        y0[static_cast<std::size_t>((i - 1) * nb + b)] = user[static_cast<std::size_t>(b * m + i)];
      }
    }
    double jump = 0.0, jump_time = -1.0;
    if (p.feedforward && Thc(1) > 0 && y0[3] != 0.0) {
      jump = y0[3];
      jump_time = Thc(1);
      y0[3] = 0.0;
    }
    const auto steps = static_cast<std::size_t>(std::llround(t_end / H));
    yl.assign(steps + 1, std::vector<double>(size));
    yr = yl;
    fl = yl;
    fr = yl;
    // Left value at 0: the history's.
    yr[0] = y0;
    for (std::int64_t i = 1; i <= n; ++i) {
      for (int b = 0; b < nb; ++b) {
        const auto idx = static_cast<std::size_t>((i - 1) * nb + b);
        yl[0][idx] = b == 0 ? y0[idx] : b == 1 ? y0[idx] : 0.0;
      }
    }
    std::vector<double> k1(size), k2(size), k3(size), k4(size), s(size);
    for (std::size_t g = 0; g < steps; ++g) {
      const double t = static_cast<double>(g) * H;
      if (g > 0 && std::abs(t - jump_time) < 1e-9) {
        yr[g] = yl[g];
        yr[g][3] += jump;
      }
      Rhs(t, yr[g], k1, false);
      fr[g] = k1;
      if (g == 0) fl[0] = k1;
      for (std::size_t k = 0; k < size; ++k) s[k] = yr[g][k] + 0.5 * H * k1[k];
      Rhs(t + 0.5 * H, s, k2, true);
      for (std::size_t k = 0; k < size; ++k) s[k] = yr[g][k] + 0.5 * H * k2[k];
      Rhs(t + 0.5 * H, s, k3, true);
      for (std::size_t k = 0; k < size; ++k) s[k] = yr[g][k] + H * k3[k];
      const double t1 = static_cast<double>(g + 1) * H;
      Rhs(t1, s, k4, true);
      for (std::size_t k = 0; k < size; ++k) {
        yl[g + 1][k] = yr[g][k] + H / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]);
      }
      yr[g + 1] = yl[g + 1];
      Rhs(t1, yl[g + 1], fl[g + 1], true);
    }
  }
  // Follower i's quantity b at grid time t (right value).
  double At(double t, std::int64_t i, int b) const {
    return yr[static_cast<std::size_t>(std::llround(t / H))]
             [static_cast<std::size_t>((i - 1) * nb + b)];
  }
};

struct DelayCase {
  const char* name;
  Preset preset;
  double sensing, comm, actuation;
  bool profile;
  bool per_vehicle = false;
};

void PrintTo(const DelayCase& c, std::ostream* os) { *os << c.name; }

PlatoonParams CaseParams(const DelayCase& c) {
  PlatoonParams p;
  ApplyPreset(c.preset, p);
  p.n = 5;
  p.sensing_delay = c.sensing;
  p.comm_delay = c.comm;
  p.actuation_delay = c.actuation;
  if (c.per_vehicle) {
    // Per-follower sensing delays, multiples of the grid.
    p.per_vehicle.sensing_delay = {0.1, 0.05, 0.15, 0.1, 0.2};
  }
  return p;
}

Scenario CaseScenario(const DelayCase& c) {
  Scenario s;
  if (c.profile) {
    s.kind = ScenarioKind::kProfile;
    s.profile = {{0.0, 10.0}, {2.0, 12.0}, {5.0, 9.0}};
  }
  return s;
}

class DelayReferenceTest : public ::testing::TestWithParam<DelayCase> {};

// The method of steps against the RK4 reference at H = 0.005 and 0.0025 s over 12 s: the two
// references agree to 1e-6 (so the finer one's own error, about their difference / 15 at order
// 4, is below 1e-7), and the integrator (rtol = atol = 1e-11) matches the finer one to 1e-6 in
// every follower's z, v, a at every sample: with every step capped at the smallest delay (the
// default) and with overlapping steps (the sweeps on the step's own extension).
TEST_P(DelayReferenceTest, MatchesFixedStepMethodOfSteps) {
  const DelayCase c = GetParam();
  const PlatoonParams p = CaseParams(c);
  const Scenario sc = CaseScenario(c);
  const double t_end = 12.0;
  Ref coarse, fine;
  coarse.p = fine.p = p;
  coarse.sc = fine.sc = sc;
  coarse.H = 0.005;
  fine.H = 0.0025;
  coarse.Run(t_end);
  fine.Run(t_end);
  std::vector<double> times;
  for (int k = 1; k <= 48; ++k) times.push_back(0.25 * k);
  for (const bool overlap : {true, false}) {
    SCOPED_TRACE(overlap ? "overlapping steps" : "steps capped at the smallest delay");
    SolverOptions options;
    options.rtol = options.atol = 1e-11;
    options.delay_overlap = overlap;
    double worst_ref = 0.0, worst = 0.0;
    Sampler sampler(p, sc, SampleGrid(times), [&](const StateView& v) {
      for (std::int64_t i = 1; i <= p.n; ++i) {
        const double mine[3] = {v.z(i), v.v(i), v.a(i)};
        for (int b = 0; b < 3; ++b) {
          worst_ref = std::max(worst_ref, std::abs(coarse.At(v.t(), i, b) - fine.At(v.t(), i, b)));
          worst = std::max(worst, std::abs(mine[b] - fine.At(v.t(), i, b)));
        }
      }
    });
    const SimulationResult r = Simulate(p, sc, t_end, options, sampler);
    ASSERT_EQ(r.status, SimulationStatus::kCompleted);
    EXPECT_LT(worst_ref, 1e-6) << "the reference's own error";
    EXPECT_LT(worst, 1e-6);
    EXPECT_GT(r.stats.history_bytes, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DelayReferenceTest,
    ::testing::Values(DelayCase{"paper_sensing_step", Preset::kPaper, 0.1, 0, 0, false},
                      DelayCase{"paper_actuation_step", Preset::kPaper, 0, 0, 0.05, false},
                      DelayCase{"paper_both_profile", Preset::kPaper, 0.1, 0, 0.05, true},
                      DelayCase{"paper_per_vehicle_step", Preset::kPaper, 0.1, 0, 0, false, true},
                      DelayCase{"cacc_sensing_profile", Preset::kPloegCacc, 0.1, 0, 0, true},
                      DelayCase{"cacc_comm_step", Preset::kPloegCacc, 0, 0.2, 0, false},
                      DelayCase{"cacc_comm_profile", Preset::kPloegCacc, 0, 0.2, 0, true},
                      DelayCase{"cacc_actuation_step", Preset::kPloegCacc, 0, 0, 0.1, false},
                      DelayCase{"cacc_all_step", Preset::kPloegCacc, 0.1, 0.2, 0.05, false},
                      DelayCase{"cacc_all_profile", Preset::kPloegCacc, 0.1, 0.2, 0.05, true},
                      DelayCase{"acc_sensing_step", Preset::kAcc, 0.1, 0, 0, false},
                      DelayCase{"acc_actuation_step", Preset::kAcc, 0, 0, 0.05, false}),
    [](const auto& info) { return std::string(info.param.name); });

// A small sensing delay (2 ms) under overlapping steps (the default): the steps pass the delay
// (the longest is over 20 tau, the run takes under a quarter of the capped run's steps), and
// the samples agree with the capped method of steps to 1e-6 (rtol = atol = 1e-10; both match
// the RK4 reference above).
// Passes every step on to `inner` and keeps the longest step taken.
struct LongestStep : StepObserver {
  LongestStep(StepObserver& inner, double& longest) : inner(inner), longest(longest) {}
  void OnStart(const std::vector<double>& y0) override { inner.OnStart(y0); }
  void OnStep(const DenseStep& step) override {
    longest = std::max(longest, step.t1() - step.t0());
    inner.OnStep(step);
  }
  StepObserver& inner;
  double& longest;
};

TEST(DelayIntegratorTest, OverlappingStepsPassTheSmallestDelay) {
  EXPECT_TRUE(SolverOptions{}.delay_overlap);
  PlatoonParams p;
  p.n = 5;
  p.sensing_delay = 0.002;
  const Scenario sc;
  const double t_end = 20.0;
  struct Run {
    std::vector<double> z;
    double longest = 0.0;
    SimulationResult result;
  };
  const auto run = [&](bool overlap) {
    Run out;
    SolverOptions options;
    options.rtol = options.atol = 1e-10;
    options.delay_overlap = overlap;
    Sampler sampler(p, sc, SampleTimes(t_end, 0.5), [&](const StateView& v) {
      for (std::int64_t i = 1; i <= p.n; ++i) out.z.push_back(v.z(i));
    });
    LongestStep observer(sampler, out.longest);
    out.result = Simulate(p, sc, t_end, options, observer);
    return out;
  };
  const Run overlap = run(true), capped = run(false);
  ASSERT_EQ(overlap.result.status, SimulationStatus::kCompleted);
  ASSERT_EQ(capped.result.status, SimulationStatus::kCompleted);
  EXPECT_GT(overlap.longest, 20 * p.sensing_delay);
  EXPECT_LE(capped.longest, p.sensing_delay * (1 + 1e-12));
  EXPECT_LT(4 * overlap.result.stats.steps, capped.result.stats.steps);
  ASSERT_EQ(overlap.z.size(), capped.z.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < overlap.z.size(); ++k) {
    worst = std::max(worst, std::abs(overlap.z[k] - capped.z[k]));
  }
  EXPECT_LT(worst, 1e-6);
}

// The default (overlapping steps, two sweeps where the measured contraction allows) against
// the capped method of steps where most steps pass the delay: the paper's leader step with
// theta_s = 0.1 s at N = 30 over 300 s at the default tolerances (1e-8); the steps reach over
// 2 theta_s and the positions and velocities of every follower agree to 1e-6 at every second.
TEST(DelayIntegratorTest, DefaultMatchesTheCappedMethodWhereStepsOverlap) {
  PlatoonParams p;
  p.n = 30;
  p.sensing_delay = 0.1;
  const Scenario sc;
  const double t_end = 300.0;
  const auto run = [&](bool capped, double* longest) {
    std::vector<double> out;
    SolverOptions options;
    if (capped) options.delay_overlap = false;
    Sampler sampler(p, sc, SampleTimes(t_end, 1.0), [&](const StateView& v) {
      for (std::int64_t i = 1; i <= p.n; ++i) {
        out.push_back(v.z(i));
        out.push_back(v.v(i));
      }
    });
    LongestStep observer(sampler, *longest);
    EXPECT_EQ(Simulate(p, sc, t_end, options, observer).status, SimulationStatus::kCompleted);
    return out;
  };
  double longest_default = 0.0, longest_capped = 0.0;
  const std::vector<double> overlap = run(false, &longest_default);
  const std::vector<double> capped = run(true, &longest_capped);
  EXPECT_GT(longest_default, 2 * p.sensing_delay);
  EXPECT_LE(longest_capped, p.sensing_delay * (1 + 1e-12));
  ASSERT_EQ(overlap.size(), capped.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < overlap.size(); ++k) {
    worst = std::max(worst, std::abs(overlap[k] - capped[k]));
  }
  EXPECT_LT(worst, 1e-6);
}

// The active window of a delayed run that starts at rest (the leader step) is bitwise the run
// over every vehicle: N = 300 over 40 s (the motion reaches about a third of it), each
// delay kind and the two step modes, every follower's z, v, a at every second; the window's
// average is below N.
TEST(DelayIntegratorTest, ActiveWindowIsBitwiseTheFullRun) {
  struct Case {
    Preset preset;
    double sensing, comm, actuation;
  };
  for (const Case& c :
       {Case{Preset::kPaper, 0.1, 0.0, 0.05}, Case{Preset::kPloegCacc, 0.1, 0.2, 0.05}}) {
    for (const bool overlap : {true, false}) {
      PlatoonParams p;
      ApplyPreset(c.preset, p);
      p.n = 300;
      p.sensing_delay = c.sensing;
      p.comm_delay = c.comm;
      p.actuation_delay = c.actuation;
      const Scenario sc;
      const double t_end = 40.0;
      const auto run = [&](bool window, SimulationResult* result) {
        std::vector<double> out;
        SolverOptions options;
        options.delay_overlap = overlap;
        options.active_window = window;
        Sampler sampler(p, sc, SampleTimes(t_end, 1.0), [&](const StateView& v) {
          for (std::int64_t i = 1; i <= p.n; ++i) {
            out.push_back(v.z(i));
            out.push_back(v.v(i));
            out.push_back(v.a(i));
          }
        });
        *result = Simulate(p, sc, t_end, options, sampler);
        return out;
      };
      SimulationResult windowed, full;
      const std::vector<double> a = run(true, &windowed), b = run(false, &full);
      ASSERT_EQ(windowed.status, SimulationStatus::kCompleted);
      EXPECT_EQ(a, b) << PresetName(c.preset) << (overlap ? " overlapping" : " capped");
      EXPECT_EQ(windowed.stats.steps, full.stats.steps);
      EXPECT_LT(windowed.stats.window_rows, full.stats.window_rows * 3 / 4);
    }
  }
}

// Zero delays given explicitly take the delay-free path: bitwise the same samples.
TEST(DelayIntegratorTest, ZeroDelaysAreBitwiseTheDelayFreeRun) {
  for (Preset preset : {Preset::kPaper, Preset::kPloegCacc}) {
    PlatoonParams p;
    ApplyPreset(preset, p);
    p.n = 20;
    PlatoonParams zero = p;
    zero.sensing_delay = zero.comm_delay = zero.actuation_delay = 0.0;
    zero.per_vehicle.sensing_delay.assign(20, 0.0);
    Scenario sc;
    std::vector<double> a, b;
    const auto run = [&](const PlatoonParams& q, std::vector<double>& out) {
      Sampler s(q, sc, SampleTimes(30.0, 0.5), [&](const StateView& v) {
        for (std::int64_t i = 0; i <= q.n; ++i) out.push_back(v.z(i));
      });
      Simulate(q, sc, 30.0, SolverOptions{}, s);
    };
    run(p, a);
    run(zero, b);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << k;
  }
}

// The leader's A sin(W t) at a delayed CACC platoon: after the transient the amplitude ratio
// |X_N| / |X_0| (a least-squares fit of c + a cos W t + b sin W t over 10 whole periods) is
// |T_N(j W)| of FamilyTransfer, delays included, to 1e-5.
TEST(DelayIntegratorTest, SteadySineHasTheTransferFunctionsGain) {
  PlatoonParams p;
  ApplyPreset(Preset::kPloegCacc, p);
  p.n = 6;
  p.sensing_delay = 0.05;
  p.comm_delay = 0.1;
  p.actuation_delay = 0.02;
  Scenario sc;
  sc.leader_velocity = 0.0;
  sc.sine_amplitude = 1.0;
  sc.sine_frequency = 0.8;
  const double w = sc.sine_frequency;
  const double period = 2 * std::numbers::pi / w;
  const double t0 = 150.0, t_end = t0 + 10 * period;
  std::vector<double> times;
  for (int k = 0; k < 2000; ++k) times.push_back(t0 + (t_end - t0) * k / 2000.0);
  Eigen::MatrixXd a(times.size(), 3);
  Eigen::VectorXd zn(times.size());
  std::size_t row = 0;
  Sampler sampler(p, sc, SampleGrid(times), [&](const StateView& v) {
    a(row, 0) = 1.0;
    a(row, 1) = std::cos(w * v.t());
    a(row, 2) = std::sin(w * v.t());
    zn(row) = v.z(p.n);
    ++row;
  });
  SolverOptions options;
  options.rtol = options.atol = 1e-10;
  ASSERT_EQ(Simulate(p, sc, t_end, options, sampler).status, SimulationStatus::kCompleted);
  const Eigen::Vector3d fit = a.colPivHouseholderQr().solve(zn);
  const double measured = std::hypot(fit(1), fit(2)) / sc.sine_amplitude;
  std::vector<std::complex<double>> t;
  ASSERT_TRUE(FamilyTransfer(p).EvaluateAll({0.0, w}, t));
  EXPECT_NEAR(measured, std::abs(t.back()), 1e-5);
  // And the same without delays (the sine on the delay-free path).
  PlatoonParams free = p;
  free.sensing_delay = free.comm_delay = free.actuation_delay = 0.0;
  row = 0;
  Sampler again(free, sc, SampleGrid(times),
                [&](const StateView& v) { zn(static_cast<Eigen::Index>(row++)) = v.z(free.n); });
  ASSERT_EQ(Simulate(free, sc, t_end, options, again).status, SimulationStatus::kCompleted);
  const Eigen::Vector3d fit0 = a.colPivHouseholderQr().solve(zn);
  ASSERT_TRUE(FamilyTransfer(free).EvaluateAll({0.0, w}, t));
  EXPECT_NEAR(std::hypot(fit0(1), fit0(2)), std::abs(t.back()), 1e-5);
}

TEST(DelayIntegratorTest, RefusesBadInput) {
  PlatoonParams p;
  p.n = 10;
  for (double bad : {-0.1, std::nan(""), 2e4}) {
    PlatoonParams q = p;
    q.sensing_delay = bad;
    EXPECT_NE(testing::ErrorOf([&] { q.Validate(); }).find("sensing_delay"), std::string::npos);
  }
  // Too many history samples: state 4 x 100001 x (1000 / 1e-3 + 1).
  PlatoonParams many = p;
  many.n = 100000;
  many.sensing_delay = 1000.0;
  many.per_vehicle.sensing_delay.assign(100000, 1000.0);
  many.per_vehicle.sensing_delay[5] = 1e-3;
  EXPECT_NE(testing::ErrorOf([&] { ValidateDelayHistory(many); }).find("sensing_delay = 1000"),
            std::string::npos);
  PlatoonParams delayed = p;
  delayed.sensing_delay = 0.1;
  SolverOptions rational;
  rational.integrator = Integrator::kRational;
  NullObserver null;
  const std::string message =
      testing::ErrorOf([&] { Simulate(delayed, Scenario{}, 10.0, rational, null); });
  EXPECT_NE(message.find("integrator = \"rational\" is invalid: does not take delays"),
            std::string::npos)
      << message;
  // auto picks the method of steps.
  EXPECT_EQ(Simulate(delayed, Scenario{}, 10.0, SolverOptions{}, null).status,
            SimulationStatus::kCompleted);
}

// Breakpoints: the delays' images of the start and of each profile point, to level 6.
TEST(DelayIntegratorTest, BreakpointsAreTheDelayedImages) {
  PlatoonParams p;
  p.n = 3;
  p.sensing_delay = 0.3;
  Scenario sc;
  const std::vector<double> b = DelayBreakpoints(p, sc, 100.0);
  ASSERT_EQ(b.size(), 6u);
  for (int k = 1; k <= 6; ++k) EXPECT_NEAR(b[k - 1], 0.3 * k, 1e-12);
  p.actuation_delay = 0.1;  // delays 0.1 and 0.4: sums of up to 6
  sc.kind = ScenarioKind::kProfile;
  sc.profile = {{0.0, 1.0}, {10.0, 2.0}};
  const std::vector<double> c = DelayBreakpoints(p, sc, 100.0);
  EXPECT_TRUE(std::binary_search(c.begin(), c.end(), 10.0));
  EXPECT_NE(std::find_if(c.begin(), c.end(), [](double t) { return std::abs(t - 10.5) < 1e-12; }),
            c.end());
}

}  // namespace
}  // namespace platoon
