// The model family (model/family.h) against its defining equations, assembled independently in
// tests/test_util.cc (FamilyReference): trajectories against the matrix exponential, the
// spectrum of the system matrix, and the paper's member against the tuned paper kernels.

#include "platoon/model/family.h"

#include "platoon/model/coupling.h"

#include <gtest/gtest.h>

#include <cmath>

#include "platoon/model/coupling.h"
#include "platoon/model/presets.h"
#include "platoon/model/system_matrix.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

Scenario Profile() {
  Scenario s;
  s.kind = ScenarioKind::kProfile;
  s.profile = {{0.0, 2.0}, {3.0, 2.0}, {5.0, 0.5}, {8.0, 1.0}};
  s.spacing = 5.0;
  return s;
}

// Trajectories to 1e-7 (absolute, m) at rtol = atol = 1e-10 against exp(A t) of the reference,
// with auto (the rational method for every one of these members) and with dopri5.
TEST(FamilyModelTest, TrajectoriesMatchTheMatrixExponential) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    for (const Scenario& scenario : {Scenario{}, Profile()}) {
      for (const Integrator integrator : {Integrator::kAuto, Integrator::kDopri5}) {
        SolverOptions o;
        o.rtol = o.atol = 1e-10;
        o.integrator = integrator;
        const std::vector<double> times = {0.5, 2.0, 4.0, 6.5, 10.0};
        testing::FullStateRecorder rec(times);
        const SimulationResult res = Simulate(c.params, scenario, 10.0, o, rec);
        ASSERT_EQ(res.status, SimulationStatus::kCompleted) << c.name;
        EXPECT_EQ(res.stats.integrator,
                  integrator == Integrator::kAuto ? Integrator::kRational : Integrator::kDopri5)
            << c.name;
        const testing::FamilyReference ref(c.params, scenario.spacing);
        ASSERT_EQ(rec.states.size(), times.size());
        for (std::size_t k = 0; k < times.size(); ++k) {
          const std::vector<double> z = ref.Positions(scenario, times[k]);
          for (std::int64_t i = 0; i <= c.params.n; ++i) {
            EXPECT_NEAR(rec.states[k][static_cast<std::size_t>(i)], z[i], 1e-7)
                << c.name << " " << ScenarioName(scenario.kind) << " "
                << IntegratorName(integrator) << " t = " << times[k] << " vehicle " << i;
          }
        }
      }
    }
  }
}

// The library's system matrix (z, z', z''[, U] coordinates, the leader with constant
// acceleration) carries the library's initial state to the reference's positions: exp(M t) y0
// to 1e-9 at t = 3 s and 8 s (leader step).
TEST(FamilyModelTest, SystemMatrixCarriesTheReferenceMotion) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    const Scenario step;
    const Eigen::MatrixXd m = SystemMatrix(c.params);
    const std::vector<double> y0 = step.InitialState(c.params);
    ASSERT_EQ(m.rows(), static_cast<Eigen::Index>(y0.size())) << c.name;
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(y0.data(), m.rows());
    const testing::FamilyReference ref(c.params);
    for (double t : {3.0, 8.0}) {
      const Eigen::VectorXd yt = testing::ExpOf(m, t) * y;
      const std::vector<double> z = ref.Positions(step, t);
      for (std::int64_t i = 0; i <= c.params.n; ++i) {
        EXPECT_NEAR(yt(i), z[i], 1e-9) << c.name << " t = " << t << " vehicle " << i;
      }
    }
  }
}

// The paper's member through the family's right-hand side is the paper's platoon: forcing the
// generic path (a look-ahead weight list that is not the paper's, yet the same row) gives the
// tuned kernels' trajectory to 1e-9.
TEST(FamilyModelTest, PaperMemberMatchesTheTunedKernels) {
  PlatoonParams paper;
  paper.n = 12;
  PlatoonParams generic = paper;
  generic.look_ahead = 2;
  generic.look_ahead_weights = {1.0, 0.0};  // w_2 = 0: the paper's row, through FamilyModel
  ASSERT_FALSE(generic.paper_member());
  const FamilyModel family(generic);
  const Coupling coupling(paper);
  for (std::int64_t i = 1; i <= paper.n; ++i) {
    const CouplingRow want = coupling.row(i);
    const FamilyRow got = family.Row(i);
    double self = 0.0;
    for (int t = 0; t < got.count; ++t) {
      if (got.terms[static_cast<std::size_t>(t)].j == i) self = got.terms[static_cast<std::size_t>(t)].z;
    }
    EXPECT_EQ(self, -(want.gx * want.x.diag)) << i;
  }
  SolverOptions o;
  o.rtol = o.atol = 1e-10;
  o.integrator = Integrator::kDopri5;
  testing::FullStateRecorder a({5.0, 20.0}), b({5.0, 20.0});
  Simulate(paper, Scenario{}, 20.0, o, a);
  Simulate(generic, Scenario{}, 20.0, o, b);
  for (std::size_t k = 0; k < 2; ++k) {
    for (std::int64_t i = 0; i <= paper.n; ++i) {
      EXPECT_NEAR(a.states[k][i], b.states[k][i], 1e-9);
    }
  }
}

TEST(FamilyModelTest, StencilRowOfThePaperIsExact) {
  // Row sums zero, diagonal exactly 1 + W for one unit predecessor, regular boundary at N.
  for (double rho : {0.0, 0.1, 0.3, 0.4, 0.5, 0.77, 1.0}) {
    const GapWeights g = StencilRow(9, 4, rho, 1, {}, 0.3);
    EXPECT_EQ(g.self, 1.0 + 0.3);
    EXPECT_EQ(g.pred[0], 1.0 - rho);
    EXPECT_EQ(g.rear, rho);
    const GapWeights tail = StencilRow(9, 9, rho, 1, {}, 0.0);
    EXPECT_EQ(tail.pred[0], 1.0);
    EXPECT_EQ(tail.rear, 0.0);
  }
  const GapWeights la = StencilRow(9, 5, 0.25, 3, {1.0, 0.5, 0.25}, 0.2);
  EXPECT_DOUBLE_EQ(la.pred[0] + la.pred[1] + la.pred[2] + la.rear + la.leader, la.self);
  EXPECT_DOUBLE_EQ(la.self_moment, 0.75 * (1 + 2 * 0.5 + 3 * 0.25) + 0.2 * 5);
  // Vehicle 2 sees two predecessors only: the leader is its second.
  const GapWeights two = StencilRow(9, 2, 0.25, 3, {}, 0.0);
  EXPECT_EQ(two.pred[2], 0.0);
  EXPECT_EQ(two.pred[1], 0.75);
}

TEST(FamilyModelTest, UndefinedCombinationsAreRefused) {
  PlatoonParams p;
  p.headway = 1.0;
  p.order = 2;
  EXPECT_EQ(testing::ErrorOf([&] { p.Validate(); }),
            "headway = 1 is invalid: is not defined for order 2 (the double integrator x'' = U)");
  PlatoonParams ring;
  ring.topology = Topology::kCircular;
  ring.plant = Plant::kLag;
  EXPECT_NE(testing::ErrorOf([&] { ring.Validate(); }).find("plant = \"lag\" is invalid"),
            std::string::npos);
  PlatoonParams ff;
  ff.feedforward = true;
  EXPECT_EQ(testing::ErrorOf([&] { ff.Validate(); }),
            "feedforward = true is invalid: needs plant = \"lag\" (Ploeg's CACC)");
  ff.plant = Plant::kLag;
  EXPECT_EQ(testing::ErrorOf([&] { ff.Validate(); }),
            "feedforward = true is invalid: needs headway > 0 (h U' = -U + ...)");
  PlatoonParams la;
  la.look_ahead = 4;
  EXPECT_EQ(testing::ErrorOf([&] { la.Validate(); }), "look_ahead = 4 is invalid: must be 1, 2 or 3");
  la.look_ahead = 2;
  la.look_ahead_weights = {1.0};
  EXPECT_NE(testing::ErrorOf([&] { la.Validate(); }).find("one weight per predecessor"),
            std::string::npos);
  PlatoonParams tau;
  tau.tau = 0.0;
  EXPECT_EQ(testing::ErrorOf([&] { tau.Validate(); }), "tau = 0 is invalid: must be > 0");
}

}  // namespace
}  // namespace platoon
