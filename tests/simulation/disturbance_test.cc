// Disturbances (model/disturbance.h) against an independent truth: the controller-state form of
// eq. vehmod, x'' = -a v + c + d, c' = eps (order 3; order 2: x'' = eps + d), assembled here
// from the test's reference Laplacians and augmented with the force's own states (a constant
// per step or pulse, an oscillator (sin, cos) per sine), integrated by exp(M dt) between the
// switching times.

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "platoon/model/disturbance.h"
#include "platoon/model/system_matrix.h"
#include "platoon/simulation/rational_integrator.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

using testing::Sample;

// A sampled force (kind samples) has the states q = d(t) and s = its slope (q' = s, s' = 0),
// both set at each sample time from the samples (0 outside [t_0, t_K)).
//
// The reference trajectory at `times` (z and z' of every vehicle, rows 0..m-1 and m..2m-1).
std::vector<Eigen::VectorXd> Reference(const PlatoonParams& p, const Scenario& s,
                                       const std::vector<double>& times) {
  const Eigen::Index m = p.vehicles();
  const bool third = p.order == 3;
  const bool path = p.topology == Topology::kPath;
  const Eigen::MatrixXd sys = testing::ReferenceSystemMatrix(p);
  const Eigen::Index coupling_row = (p.order - 1) * m;
  const Eigen::MatrixXd kx = sys.block(coupling_row, 0, m, m);  // -Gx Lx
  const Eigen::MatrixXd kv = sys.block(coupling_row, m, m, m);  // -Gv Lv
  const Eigen::Index k = static_cast<Eigen::Index>(s.disturbances.size());
  const Eigen::Index base = p.order * m;  // x, v[, c]
  const Eigen::Index size = base + 3 * k;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(size, size);
  a.block(0, m, m, m).setIdentity();
  for (Eigen::Index i = 0; i < m; ++i) {
    if (path && i == 0) continue;  // the driven leader keeps its velocity
    if (third) {
      a(m + i, m + i) = -p.Vehicle(i).friction;
      a(m + i, 2 * m + i) = 1.0;
      a.row(2 * m + i).head(2 * m) << kx.row(i), kv.row(i);
    } else {
      a.row(m + i).head(2 * m) << kx.row(i), kv.row(i);
    }
  }
  for (Eigen::Index d = 0; d < k; ++d) {
    const Disturbance& dist = s.disturbances[static_cast<std::size_t>(d)];
    const Eigen::Index q = base + 3 * d, sn = q + 1, cs = q + 2;
    a(m + dist.vehicle, q) = 1.0;  // the constant part
    a(m + dist.vehicle, sn) = dist.amplitude;
    a(sn, cs) = dist.p;
    a(cs, sn) = -dist.p;
    if (dist.kind == DisturbanceKind::kSamples) {
      a(m + dist.vehicle, sn) = 0.0;
      a(sn, cs) = a(cs, sn) = 0.0;
      a(q, sn) = 1.0;  // q' = s
    }
  }
  // The undisturbed initial state of the scenario; c = z'' + a z' (the integrator's state).
  Scenario undisturbed = s;
  undisturbed.disturbances.clear();
  const std::vector<double> y0 = undisturbed.InitialState(p);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(size);
  for (Eigen::Index i = 0; i < 2 * m; ++i) x[i] = y0[static_cast<std::size_t>(i)];
  if (third) {
    for (Eigen::Index i = 0; i < m; ++i) {
      x[2 * m + i] = y0[static_cast<std::size_t>(2 * m + i)] + p.Vehicle(i).friction * x[m + i];
    }
  }
  // Switching times, then the piecewise integration.
  std::vector<double> events = times;
  for (const Disturbance& d : s.disturbances) {
    events.push_back(d.t0);
    if (d.kind == DisturbanceKind::kPulse) events.push_back(d.t0 + d.p);
    for (const ForceSample& sample : d.samples) events.push_back(sample.t);
  }
  std::sort(events.begin(), events.end());
  events.erase(std::unique(events.begin(), events.end()), events.end());
  const auto set_forces = [&](double t) {
    for (Eigen::Index d = 0; d < k; ++d) {
      const Disturbance& dist = s.disturbances[static_cast<std::size_t>(d)];
      const Eigen::Index q = base + 3 * d;
      const bool on =
          t >= dist.t0 && (dist.kind != DisturbanceKind::kPulse || t < dist.t0 + dist.p);
      if (dist.kind == DisturbanceKind::kSamples) {
        const std::vector<ForceSample>& f = dist.samples;
        for (std::size_t j = 0; j < f.size(); ++j) {
          if (f[j].t != t) continue;  // between samples the states carry on
          const bool last = j + 1 == f.size();
          x[q] = last ? 0.0 : f[j].d;
          x[q + 1] = last ? 0.0 : (f[j + 1].d - f[j].d) / (f[j + 1].t - f[j].t);
        }
        continue;
      }
      if (dist.kind == DisturbanceKind::kSine) {
        x[q] = 0.0;
        if (t == dist.t0) {  // sin(W (t - T0)) and cos(W (t - T0)) start at (0, 1)
          x[q + 1] = 0.0;
          x[q + 2] = 1.0;
        }
        if (!on) x[q + 1] = x[q + 2] = 0.0;
      } else {
        x[q] = on ? dist.amplitude : 0.0;
        x[q + 1] = x[q + 2] = 0.0;
      }
    }
  };
  std::vector<Eigen::VectorXd> out;
  double t = 0.0;
  std::size_t next = 0;
  set_forces(0.0);
  const auto record = [&] {
    while (next < times.size() && times[next] == t) {
      out.push_back(x.head(2 * m));
      ++next;
    }
  };
  record();
  for (double e : events) {
    if (e <= t) continue;
    x = (a * (e - t)).exp() * x;
    t = e;
    record();
    set_forces(t);
  }
  return out;
}

struct DisturbanceCase {
  std::int64_t n;
  Topology topology;
  int order;
  Integrator integrator;
  bool heterogeneous;
  double leader_velocity;
  ScenarioKind kind = ScenarioKind::kLeaderStep;
};

std::string Name(const DisturbanceCase& c) {
  return std::string(TopologyName(c.topology)) + "_order" + std::to_string(c.order) + "_n" +
         std::to_string(c.n) + "_" + std::string(IntegratorName(c.integrator)) +
         (c.heterogeneous ? "_heterogeneous" : "") + (c.leader_velocity == 0 ? "_rest" : "") +
         (c.kind == ScenarioKind::kInitial ? "_initial" : "");
}

class DisturbanceExpmTest : public ::testing::TestWithParam<DisturbanceCase> {};

// At rtol = atol = 1e-10 every z_i and z_i' agree with the reference to 1e-7 (relative to
// max(1, |y|)). Both integrators run a step, a pulse and a sine together (the rational
// method: order 3 steps and pulses as jumps of z'', order 2 as constant forces of their
// segments, the sine as an oscillator). N = 7 starts the step at T0 = 0 (a jump of the
// initial state).
TEST_P(DisturbanceExpmTest, MatchesAugmentedMatrixExponential) {
  const DisturbanceCase c = GetParam();
  PlatoonParams p;
  p.n = c.n;
  p.topology = c.topology;
  p.order = c.order;
  if (c.heterogeneous) p = testing::Heterogeneous(p, static_cast<unsigned>(c.n + 11));
  Scenario s;
  s.leader_velocity = c.leader_velocity;
  s.kind = c.kind;
  s.vehicle = c.n / 3;
  const bool ring = c.topology == Topology::kCircular;
  const std::int64_t j1 = c.n / 2, j2 = c.n, j3 = ring ? 0 : 1;
  const double t_step = c.n == 7 ? 0.0 : 1.5;
  s.disturbances.push_back({DisturbanceKind::kStep, std::max<std::int64_t>(j1, 1), 0.7, t_step});
  s.disturbances.push_back({DisturbanceKind::kPulse, j2, -1.2, 2.25, 3.5});
  s.disturbances.push_back({DisturbanceKind::kSine, j3, 0.8, 4.0, 1.3});
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-10;
  opt.integrator = c.integrator;
  const std::vector<double> times = {0.0, 1.5, 2.0, 2.25, 4.0, 5.75, 9.0, 17.0, 30.0};
  const auto samples = Sample(p, s, times, opt);
  ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
  EXPECT_EQ(samples.result.stats.integrator, c.integrator);
  const std::vector<Eigen::VectorXd> ref = Reference(p, s, times);
  ASSERT_EQ(ref.size(), times.size());
  ASSERT_EQ(samples.t.size(), times.size());
  const std::int64_t m = p.vehicles();
  double moved = 0.0;  // the disturbance moves the platoon even at rest
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double scale = std::max(1.0, ref[k].cwiseAbs().maxCoeff());
    for (std::int64_t i = 0; i < m; ++i) {
      EXPECT_NEAR(samples.z[k][i], ref[k][i], 1e-7 * scale) << "z_" << i << " at t = " << times[k];
      EXPECT_NEAR(samples.v[k][i], ref[k][m + i], 1e-7 * scale)
          << "v_" << i << " at t = " << times[k];
      if (i > 0) moved = std::max(moved, std::abs(ref[k][i] - ref[k][0]));
    }
  }
  EXPECT_GT(moved, 1e-2);
}

std::vector<DisturbanceCase> Cases() {
  std::vector<DisturbanceCase> cases;
  for (std::int64_t n : {7, 30}) {
    for (Topology t : {Topology::kPath, Topology::kCircular}) {
      for (int order : {2, 3}) {
        for (bool het : {false, true}) {
          cases.push_back({n, t, order, Integrator::kDopri5, het, het ? 0.0 : 1.0});
          cases.push_back({n, t, order, Integrator::kRational, het, het ? 1.0 : 0.0});
          if (n == 7 && het) {  // the displaced vehicle of the initial scenario
            cases.push_back({n, t, order, Integrator::kDopri5, het, 0.0, ScenarioKind::kInitial});
            cases.push_back({n, t, order, Integrator::kRational, het, 0.0, ScenarioKind::kInitial});
          }
        }
      }
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllModels, DisturbanceExpmTest, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return Name(info.param); });

// A profile scenario with a pulse whose end coincides with a profile point: one breakpoint.
// A sampled force (ramps up, holds, ramps down through zero, then a jump back to 0 at its
// last sample) with a step on another vehicle, both integrators' paths where they apply
// (dopri5: the rational method carries no sampled force), orders 2 and 3, path and ring:
// to 1e-7 of the augmented exponential at rtol = atol = 1e-10, as above.
TEST(DisturbanceTest, SampledForceMatchesAugmentedMatrixExponential) {
  for (Topology topology : {Topology::kPath, Topology::kCircular}) {
    for (int order : {2, 3}) {
      for (double first : {0.0, 1.0}) {
        PlatoonParams p;
        p.n = 9;
        p.topology = topology;
        p.order = order;
        Scenario s;
        s.leader_velocity = 0.5;
        Disturbance d;
        d.kind = DisturbanceKind::kSamples;
        d.vehicle = 4;
        d.samples = {{first, 0.3}, {2.0, 1.0}, {3.5, 1.0}, {6.0, -0.4}, {8.0, 0.2}};
        d.t0 = first;
        s.disturbances.push_back(d);
        s.disturbances.push_back({DisturbanceKind::kStep, 7, -0.5, 2.0});
        s.Validate(p);
        SolverOptions opt;
        opt.rtol = opt.atol = 1e-10;
        const std::vector<double> times = {0.0, 1.0, 2.7, 5.0, 8.0, 12.0, 25.0};
        const auto run = Sample(p, s, times, opt);
        ASSERT_EQ(run.result.status, SimulationStatus::kCompleted);
        EXPECT_EQ(run.result.stats.integrator, Integrator::kDopri5);
        const std::vector<Eigen::VectorXd> ref = Reference(p, s, times);
        ASSERT_EQ(ref.size(), times.size());
        const std::int64_t m = p.vehicles();
        for (std::size_t k = 0; k < times.size(); ++k) {
          const double scale = std::max(1.0, ref[k].cwiseAbs().maxCoeff());
          for (std::int64_t i = 0; i < m; ++i) {
            EXPECT_NEAR(run.z[k][i], ref[k][i], 1e-7 * scale)
                << TopologyName(topology) << " order " << order << " z_" << i << " t " << times[k];
            EXPECT_NEAR(run.v[k][i], ref[k][m + i], 1e-7 * scale)
                << TopologyName(topology) << " order " << order << " v_" << i << " t " << times[k];
          }
        }
      }
    }
  }
}

// The samples (T0, A), (T, A) with T beyond t_end are the step A from T0, and (T0, A),
// (T0 + P, A) the pulse: the same runs to the integrator's rounding.
TEST(DisturbanceTest, SampledForceIsTheStepAndThePulse) {
  for (int order : {2, 3}) {
    PlatoonParams p;
    p.n = 20;
    p.order = order;
    SolverOptions opt;
    opt.integrator = Integrator::kDopri5;
    const std::vector<double> times = {0.0, 2.0, 5.0, 10.0, 20.0, 40.0};
    const auto run = [&](const std::string& text) {
      Scenario s;
      s.disturbances.push_back(ParseDisturbance("disturbance", text));
      s.Validate(p);
      return Sample(p, s, times, opt);
    };
    for (const auto& [sampled, reference] :
         {std::pair{"samples:5:3/0.8,100/0.8", "step:5:0.8:3"},
          std::pair{"samples:5:3/0.8,7.5/0.8", "pulse:5:0.8:3:4.5"}}) {
      const auto a = run(sampled), b = run(reference);
      for (std::size_t k = 0; k < times.size(); ++k) {
        for (std::int64_t i = 0; i <= p.n; ++i) {
          EXPECT_NEAR(a.z[k][i], b.z[k][i], 1e-12) << sampled << " order " << order << " i " << i;
        }
      }
    }
  }
}

TEST(DisturbanceTest, SampledForceTextAndBadSamples) {
  const Disturbance d = ParseDisturbance("disturbance", "samples:3: 0/1, 2.5/-1 ,4/0");
  EXPECT_EQ(d.Text(), "samples:3:0/1,2.5/-1,4/0");
  EXPECT_EQ(d.Force(1.25), 0.0);
  EXPECT_EQ(d.Force(3.25), -0.5);
  EXPECT_EQ(d.Force(4.0), 0.0);  // 0 from t_K on
  EXPECT_EQ(d.Forcing(3, 1.0, 0.0), -0.8);  // the slope of [0, 2.5)
  PlatoonParams p;
  p.n = 5;
  const auto error = [&](const std::string& text) {
    return testing::ErrorOf([&] { ParseDisturbance("disturbance", text).Validate(p); });
  };
  EXPECT_EQ(error("samples:3:0/1"),
            "disturbance = \"samples:3:0/1\" is invalid: must hold at least 2 samples t/d (here 1)");
  EXPECT_EQ(error("samples:3:0/1,2/1,1/0"),
            "disturbance = \"samples:3:0/1,2/1,1/0\" is invalid: sample 2: times must increase "
            "strictly (previous 2, here 1)");
  EXPECT_EQ(error("samples:3:0/1,nan/1"),
            "disturbance = \"samples:3:0/1,nan/1\" is invalid: sample 1: the time nan must be a "
            "finite number >= 0");
  EXPECT_EQ(error("samples:3:0/1,1/inf"),
            "disturbance = \"samples:3:0/1,1/inf\" is invalid: sample 1: the force inf must be a "
            "finite number");
  EXPECT_EQ(error("samples:9:0/1,1/1"),
            "disturbance = \"samples:9:0/1,1/1\" is invalid: the vehicle J must be a follower in "
            "1..N = 1..5 (the path leader is driven)");
  EXPECT_EQ(error("samples:3:0-1"),
            "disturbance = \"samples:3:0-1\" is invalid: each sample must be t/d, not \"0-1\"");
}

TEST(DisturbanceTest, BreakpointsMergeProfileAndSwitchingTimes) {
  Scenario s;
  s.kind = ScenarioKind::kProfile;
  s.profile = {{0.0, 1.0}, {5.0, 2.0}, {9.0, 2.0}};
  s.disturbances = {{DisturbanceKind::kPulse, 2, 1.0, 3.0, 2.0},
                    {DisturbanceKind::kSine, 1, 1.0, 0.0, 2.0},
                    {DisturbanceKind::kStep, 1, 1.0, 50.0}};
  EXPECT_EQ(s.Breakpoints(20.0), (std::vector<double>{3.0, 5.0, 9.0}));
  PlatoonParams p;
  p.n = 3;
  const auto jumps = s.Jumps(p, 5.0);
  ASSERT_EQ(jumps.size(), 1u);
  EXPECT_EQ(jumps[0].index, 2 * 4 + 2);
  EXPECT_EQ(jumps[0].delta, -1.0);
  p.order = 2;
  EXPECT_TRUE(s.Jumps(p, 5.0).empty());  // order 2: a forcing term, no jump
}

// The rational method carries every disturbance of both orders (jumps, constant forces,
// oscillators), so auto keeps it.
TEST(DisturbanceTest, AutoTakesTheRationalMethodForEveryDisturbance) {
  PlatoonParams p;
  p.n = 10;
  Scenario s;
  s.leader_velocity = 0.0;
  s.disturbances = {{DisturbanceKind::kPulse, 5, 1.0, 1.0, 2.0},
                    {DisturbanceKind::kSine, 3, 1.0, 1.0, 2.0},
                    {DisturbanceKind::kStep, 8, -0.5, 4.0}};
  for (int order : {3, 2}) {
    p.order = order;
    EXPECT_EQ(testing::SimulateWith(p, s, 20.0, Integrator::kAuto).stats.integrator,
              Integrator::kRational)
        << order;
  }
}

// Order 2 under a constant force on a path with rho_x > 1/2: the force's steady offsets grow
// geometrically along the platoon (gx_j (Lx e_d)_j = -d_j), so RationalSteadyOffset counts
// them as it counts the leader's acceleration, against an independent dense solve, and auto
// leaves such a case to dopri5.
TEST(DisturbanceTest, SteadyOffsetOfAnOrderTwoForceIsTheDenseSolve) {
  PlatoonParams p;
  p.n = 12;
  p.order = 2;
  p.rho_x = 0.7;
  Scenario s;
  s.leader_velocity = 0.0;
  s.disturbances = {{DisturbanceKind::kStep, 4, -0.8, 1.0}};
  // The followers' block of Lx (e_0 = 0 drops the leader's column).
  const Eigen::MatrixXd lx = Laplacian(p.n, p.rho_x, Topology::kPath).bottomRightCorner(p.n, p.n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(p.n);
  b(3) = 0.8 / p.gx;
  const double expected = lx.partialPivLu().solve(b).cwiseAbs().maxCoeff();
  // Both solves round at about cond(Lx) eps, cond(Lx) ~ (0.7 / 0.3)^12 ~ 3e4.
  EXPECT_NEAR(RationalSteadyOffset(p, s), expected, 1e-10 * expected);
  p.order = 3;  // the integral controller rejects a constant force: no offset
  EXPECT_EQ(RationalSteadyOffset(p, s), 0.0);
  p.order = 2;
  p.n = 60;  // offsets ~ (0.7 / 0.3)^60
  EXPECT_GT(kRationalOffsetRounding * RationalSteadyOffset(p, s), 1.0);
  EXPECT_EQ(testing::SimulateWith(p, s, 5.0, Integrator::kAuto).stats.integrator,
            Integrator::kDopri5);
}

// The integral controller rejects a constant force (order 3: G(0) = 0), so after a step the
// spacing errors return to zero; the double integrator keeps an offset.
TEST(DisturbanceTest, IntegralActionRejectsAStepForce) {
  PlatoonParams p;
  p.n = 5;
  Scenario s;
  s.leader_velocity = 0.0;
  s.disturbances = {{DisturbanceKind::kStep, 3, 1.0, 1.0}};
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-10;
  const auto third = Sample(p, s, {0.0, 400.0}, opt);
  for (std::int64_t i = 1; i <= p.n; ++i) EXPECT_NEAR(third.z[1][i], 0.0, 1e-6);
  p.order = 2;
  const auto second = Sample(p, s, {0.0, 400.0}, opt);
  EXPECT_GT(std::abs(second.z[1][3]), 1e-3);
}

TEST(DisturbanceTest, BadInputNamesFieldValueAndRule) {
  PlatoonParams p;
  p.n = 10;
  const auto message = [&](const std::string& text) -> std::string {
    try {
      Scenario s;
      s.disturbances = {ParseDisturbance("disturbance", text)};
      s.Validate(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message("step:0:1:0"),
            "disturbance = \"step:0:1:0\" is invalid: the vehicle J must be a follower in 1..N = "
            "1..10 (the path leader is driven)");
  EXPECT_NE(message("step:11:1:0").find("1..N = 1..10"), std::string::npos);
  EXPECT_NE(message("kick:1:1:0").find("unknown kind"), std::string::npos);
  EXPECT_NE(message("pulse:1:1:0:0").find("P must be a finite number > 0"), std::string::npos);
  EXPECT_NE(message("pulse:1:1:0:-1").find("P must be"), std::string::npos);
  EXPECT_NE(message("sine:1:1:0:0").find("W must be a finite number > 0"), std::string::npos);
  EXPECT_NE(message("step:1:1:-1").find("T0 must be a finite number >= 0"), std::string::npos);
  EXPECT_NE(message("step:1:1:inf").find("T0 must be"), std::string::npos);
  EXPECT_NE(message("step:1:nan:0").find("A must be a finite number"), std::string::npos);
  EXPECT_NE(message("step:1:x:0").find("the amplitude A must be a number"), std::string::npos);
  EXPECT_NE(message("step:1.5:1:0").find("J must be an integer"), std::string::npos);
  EXPECT_NE(message("step:1:1").find("a step has 4 parts"), std::string::npos);
  EXPECT_NE(message("pulse:1:1:0").find("a pulse has 5 parts"), std::string::npos);
  EXPECT_NE(message("step:1:1:0:2").find("a step has 4 parts"), std::string::npos);
  p.topology = Topology::kCircular;
  EXPECT_EQ(message("step:0:1:0"), "");  // a ring member
  EXPECT_NE(message("step:11:1:0").find("0..N = 0..10"), std::string::npos);
}

TEST(DisturbanceTest, FieldTextFormRoundTripsAndAdds) {
  SimulationSpec spec;
  SetField(spec, "disturbance", "step:10:0.5:20; pulse:25:1:10:2");
  ASSERT_EQ(spec.scenario.disturbances.size(), 2u);
  EXPECT_EQ(GetField(spec, "disturbance"), "step:10:0.5:20;pulse:25:1:10:2");
  AddField(spec, "disturbance", "sine:3:0.25:0:0.5");
  EXPECT_EQ(GetField(spec, "disturbance"), "step:10:0.5:20;pulse:25:1:10:2;sine:3:0.25:0:0.5");
  SetField(spec, "disturbance", "none");
  EXPECT_TRUE(spec.scenario.disturbances.empty());
  const auto& fields = SimulationFields();
  const auto it = std::find_if(fields.begin(), fields.end(),
                               [](const FieldInfo& f) { return f.name == "disturbance"; });
  ASSERT_NE(it, fields.end());
  EXPECT_TRUE(it->repeated);
}

}  // namespace
}  // namespace platoon
