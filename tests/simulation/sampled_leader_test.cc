// The leader from samples: --leader-file and leader_positions (scenario "positions", the
// natural cubic spline of model/leader_spline.h) against independent references.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <fstream>
#include <vector>

#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;

// The path's state at t under a leader whose jerk is constant between the samples: the
// reference system matrix with the leader's z'' row replaced by z_0''' = j and one extra state
// j (j' = 0), set per interval to (M_{k+1} - M_k) / h_k from a dense solve of the natural
// spline's equations written here, and carried by the matrix exponential interval by interval.
Eigen::VectorXd SplineReference(const PlatoonParams& params, const std::vector<PositionSample>& s,
                                const std::vector<double>& y0, double t) {
  const auto n = static_cast<Eigen::Index>(s.size());
  const std::vector<double> m_k = testing::NaturalSplineMoments(s);
  const Eigen::VectorXd moments =
      Eigen::Map<const Eigen::VectorXd>(m_k.data(), static_cast<Eigen::Index>(m_k.size()));
  const Eigen::MatrixXd base = testing::ReferenceSystemMatrix(params);
  const Eigen::Index m = params.vehicles(), size = base.rows() + 1, jerk = base.rows();
  Eigen::MatrixXd sys = Eigen::MatrixXd::Zero(size, size);
  sys.topLeftCorner(base.rows(), base.cols()) = base;
  sys.row(2 * m).setZero();
  sys(2 * m, jerk) = 1.0;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(size);
  y.head(base.rows()) = Eigen::Map<const Eigen::VectorXd>(y0.data(), base.rows());
  double now = 0.0;
  for (Eigen::Index k = 0; k + 1 < n && now < t; ++k) {
    const double end = std::min(t, s[k + 1].t);
    if (end <= now) continue;
    y[jerk] = (moments[k + 1] - moments[k]) / (s[k + 1].t - s[k].t);
    y = (sys * (end - now)).exp() * y;
    now = end;
  }
  if (now < t) {
    y[jerk] = 0.0;
    y = (sys * (t - now)).exp() * y;
  }
  return y.head(base.rows());
}

TEST(SampledLeaderTest, SplineLeaderMatchesTheMatrixExponential) {
  PlatoonParams params;
  params.n = 6;
  Scenario scenario;
  scenario.kind = ScenarioKind::kPositions;
  const std::vector<PositionSample> samples = {
      {0.0, 0.0}, {2.0, 1.5}, {5.0, 4.0}, {7.0, 4.5}, {12.0, 10.0}};
  scenario.positions = LeaderSpline(samples);
  scenario.Validate(params);
  // The breakpoints are the samples inside (0, t_end).
  EXPECT_EQ(scenario.Breakpoints(15.0), (std::vector<double>{2.0, 5.0, 7.0, 12.0}));
  SolverOptions options;
  options.rtol = options.atol = 1e-11;
  options.integrator = Integrator::kDopri5;
  const testing::Samples run = testing::Sample(params, scenario, {0.0, 3.0, 9.0, 15.0}, options);
  ASSERT_EQ(run.result.status, SimulationStatus::kCompleted);
  const std::vector<double> y0 = scenario.InitialState(params);
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const Eigen::VectorXd ref = SplineReference(params, samples, y0, run.t[k]);
    for (std::int64_t i = 0; i <= params.n; ++i) {
      // The integrator's 1e-11 tolerances against the exponential's rounding: 1e-8 m.
      EXPECT_NEAR(run.z[k][static_cast<std::size_t>(i)], ref[i], 1e-8) << "t " << run.t[k] << " i " << i;
    }
  }
}

TEST(SampledLeaderTest, LeaderIsMeasuredFromItsPositionAtZero) {
  Scenario scenario;
  scenario.kind = ScenarioKind::kPositions;
  scenario.positions = LeaderSpline({{1.0, 100.0}, {3.0, 104.0}});  // 2 m/s
  EXPECT_NEAR(scenario.Leader(0.0).z, 0.0, 1e-14);
  EXPECT_NEAR(scenario.Leader(5.0).z, 10.0, 1e-13);
  EXPECT_EQ(scenario.Leader(5.0).v, 2.0);
  PlatoonParams params;
  params.n = 3;
  params.headway = 0.5;
  const std::vector<double> y = scenario.InitialState(params);
  EXPECT_EQ(y[4 + 2], 2.0);  // uniform motion at S'(0)
  EXPECT_NEAR(y[2], -2.0 * 0.5 * 2.0, 1e-15);
}

TEST(SampledLeaderTest, VelocityFileIsTheProfile) {
  testing::TempDir dir;
  std::ofstream(dir.file("v.csv")) << "t,v\n0,1\n10,1\n15,0.5\n";
  SimulationSpec from_file, from_profile;
  SetField(from_file, "leader_file", dir.file("v.csv"));
  SetField(from_profile, "scenario", "profile");
  SetField(from_profile, "profile", "0:1,10:1,15:0.5");
  EXPECT_EQ(from_file.scenario.kind, ScenarioKind::kProfile);
  EXPECT_EQ(GetField(from_file, "profile"), GetField(from_profile, "profile"));
  EXPECT_NO_THROW(from_file.Validate());
}

TEST(SampledLeaderTest, PositionFileSetsTheSplineLeader) {
  testing::TempDir dir;
  std::ofstream(dir.file("x.csv")) << "t,x\n0,0\n2,1.5\n\n5,4\n";
  SimulationSpec spec;
  SetField(spec, "leader_file", dir.file("x.csv"));
  EXPECT_EQ(spec.scenario.kind, ScenarioKind::kPositions);
  EXPECT_EQ(GetField(spec, "leader_positions"), "0:0,2:1.5,5:4");
  EXPECT_NO_THROW(spec.Validate());
}

TEST(SampledLeaderTest, BadFilesNameFileLineAndColumn) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    std::ofstream(dir.file("bad.csv")) << text;
    return ErrorOf([&] {
      SimulationSpec spec;
      SetField(spec, "leader_file", dir.file("bad.csv"));
    });
  };
  const std::string name = "leader_file = \"" + dir.file("bad.csv") + "\" is invalid: ";
  EXPECT_EQ(error("t,v\n0,1\n2,1\n1,3\n"),
            name + "line 4, column \"t\": times must increase strictly (previous 2, here 1)");
  EXPECT_EQ(error("t,x\n0,1\n2,nan\n"), name + "line 3, column \"x\": nan must be finite");
  EXPECT_EQ(error("t,x\n0,1\n2,abc\n"), name + "line 3, column \"x\": \"abc\" must be a number");
  EXPECT_EQ(error("t,x\n0,1\n"), name + "must hold at least 2 samples below its header (it has 1)");
  EXPECT_THAT(error("time,v\n0,1\n1,2\n"), HasSubstr("line 1, column \"time\": the header must be t,v or t,x"));
  EXPECT_THAT(error("t,v\n0,1,2\n1,2\n"), HasSubstr("line 2, column \"2\": must hold 2 cells"));
  EXPECT_THAT(ErrorOf([&] {
                SimulationSpec spec;
                SetField(spec, "leader_file", dir.file("missing.csv"));
              }),
              HasSubstr("leader_file = \"" + dir.file("missing.csv") + "\" is invalid"));
}

TEST(SampledLeaderTest, InvalidSamplesNameTheField) {
  const auto error = [](const std::string& text, const std::string& scenario = "positions") {
    return ErrorOf([&] {
      SimulationSpec spec;
      SetField(spec, "scenario", scenario);
      SetField(spec, "leader_positions", text);
      spec.Validate();
    });
  };
  EXPECT_EQ(error("0:0"), "leader_positions = 1 samples is invalid: must hold at least 2 (t, x) samples");
  EXPECT_EQ(error("0:0,2:1,1:3"),
            "leader_positions[2].t = 1 is invalid: times must increase strictly (previous 2)");
  EXPECT_EQ(error("0:0,nan:1"), "leader_positions[1].t = nan is invalid: must be a finite number");
  EXPECT_EQ(error("0:0,1:inf"), "leader_positions[1].x = inf is invalid: must be a finite number");
  EXPECT_THAT(error("0:0,1:1", "leader-step"), HasSubstr("is the leader of scenario \"positions\" only"));
  EXPECT_THAT(ErrorOf([] {
                SimulationSpec spec;
                SetField(spec, "scenario", "positions");
                SetField(spec, "leader_positions", "0:0,1:1");
                SetField(spec, "integrator", "rational");
                spec.Validate();
                NullObserver observer;
                Simulate(spec.ResolvedModel(), spec.scenario, 1.0, spec.solver, observer);
              }),
              HasSubstr("integrator = \"rational\" is invalid"));
}

}  // namespace
}  // namespace platoon
