#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

using testing::ExpmSolution;
using testing::Sample;

using testing::ErrorOf;

TEST(VehicleSpecTest, FileIsReadWhenSetAndAppliedOnceNIsKnown) {
  testing::TempDir dir;
  std::ofstream(dir.file("cars.csv")) << "vehicle,gx,rho_x\n5,7.0,0.6\n2,5.5,\n";
  SimulationSpec spec;
  SetField(spec, "n", "3");
  SetField(spec, "vehicle-params", dir.file("cars.csv"));
  EXPECT_EQ(GetField(spec, "vehicle_params"), dir.file("cars.csv"));
  EXPECT_EQ(ErrorOf([&] { spec.Validate(); }),
            "vehicle_params (" + dir.file("cars.csv") +
                ", line 2) = 5 is invalid: must be a follower 1..N = 1..3");
  SetField(spec, "n", "5");  // given after the file
  spec.Validate();
  const PlatoonParams p = spec.ResolvedModel();
  EXPECT_EQ(p.per_vehicle.gx, (std::vector<double>{6.2, 5.5, 6.2, 6.2, 7.0}));
  EXPECT_EQ(p.per_vehicle.rho_x, (std::vector<double>{0.5, 0.5, 0.5, 0.5, 0.6}));
  EXPECT_TRUE(spec.model.per_vehicle.empty());  // the spec keeps what was given
  SetField(spec, "vehicle_params", "");
  EXPECT_TRUE(spec.ResolvedModel().per_vehicle.empty());
  EXPECT_NE(ErrorOf([&] {
              SetField(spec, "vehicle_params", dir.file("none.csv"));
            }).find("vehicle_params = \"" + dir.file("none.csv") + "\" is invalid"),
            std::string::npos);
}

TEST(VehicleSpecTest, SpreadSeedAndLeaderCouplingFields) {
  SimulationSpec spec;
  SetField(spec, "n", "20");
  SetField(spec, "spread", "gv=0.2, gx=0.1");
  SetField(spec, "seed", "17");
  SetField(spec, "leader_coupling", "0.25");
  EXPECT_EQ(GetField(spec, "spread"), "gx=0.1,gv=0.2");
  EXPECT_EQ(GetField(spec, "seed"), "17");
  EXPECT_EQ(spec.model.leader_coupling, 0.25);
  const PlatoonParams p = spec.ResolvedModel();
  EXPECT_EQ(p.per_vehicle.gx, SpreadVehicles(spec.model, spec.variation.spread, 17).gx);
  EXPECT_EQ(p.per_vehicle.gx.size(), 20u);
  EXPECT_EQ(p.per_vehicle.gv.size(), 20u);
  EXPECT_TRUE(p.per_vehicle.friction.empty());
  EXPECT_FALSE(p.identical());
  EXPECT_EQ(spec.ResolvedModel().per_vehicle.gv, p.per_vehicle.gv);  // pure: same every time

  EXPECT_EQ(ErrorOf([&] { SetField(spec, "spread", "gx=1"); }),
            "spread = gx=1 is invalid: the relative spread s must be in [0, 1)");
  EXPECT_EQ(ErrorOf([&] { SetField(spec, "spread", "mass=0.1"); }),
            "spread = \"mass=0.1\" is invalid: each item must be NAME=S with NAME one of "
            "friction, gx, gv, rho_x, rho_v");
  EXPECT_EQ(ErrorOf([&] { SetField(spec, "spread", "gx=0.1,gx=0.2"); }),
            "spread = \"gx=0.2\" is invalid: names a parameter twice");
  EXPECT_EQ(ErrorOf([&] { SetField(spec, "seed", "-1"); }), "seed = -1 is invalid: must be >= 0");
  // Issue 28: SplitMix64 takes every 64-bit seed; 2^63 was refused as "must be an integer".
  SetField(spec, "seed", "9223372036854775808");
  EXPECT_EQ(spec.variation.seed, std::uint64_t{1} << 63);
  SetField(spec, "seed", "18446744073709551615");
  EXPECT_EQ(spec.variation.seed, ~std::uint64_t{0});
  EXPECT_EQ(ErrorOf([&] { SetField(spec, "seed", "18446744073709551616"); }),
            "seed = \"18446744073709551616\" is invalid: must be at most 2^64 - 1");
  EXPECT_EQ(ErrorOf([&] {
              SimulationSpec s;
              SetField(s, "leader_coupling", "-1");
              s.Validate();
            }),
            "leader_coupling = -1 is invalid: must be >= 0");
  SetField(spec, "spread", "");
  EXPECT_TRUE(spec.ResolvedModel().per_vehicle.empty());
}

// A file listing every follower with the same values gives bitwise the run of the scalar
// platoon with those values, on both integrators.
TEST(VehicleSpecTest, FileOfEqualRowsReproducesTheScalarRunBitwise) {
  testing::TempDir dir;
  // Order 2 has no friction: its file has no friction column (a nonzero one is refused).
  for (const int order : {2, 3}) {
    std::ofstream f(dir.file(fmt::format("same{}.csv", order)));
    f << (order == 3 ? "vehicle,friction,gx,gv,rho_x,rho_v\n" : "vehicle,gx,gv,rho_x,rho_v\n");
    for (int i = 1; i <= 25; ++i) f << i << (order == 3 ? ",1.7" : "") << ",5.3,8.9,0.45,0.38\n";
  }
  for (Integrator integrator : {Integrator::kRational, Integrator::kDopri5}) {
    for (int order : {2, 3}) {
      SimulationSpec file;
      SetField(file, "n", "25");
      SetField(file, "order", std::to_string(order));
      SetField(file, "vehicle_params", dir.file(fmt::format("same{}.csv", order)));
      PlatoonParams scalar;
      scalar.n = 25;
      scalar.order = order;
      scalar.friction = 1.7;
      scalar.gx = 5.3;
      scalar.gv = 8.9;
      scalar.rho_x = 0.45;
      scalar.rho_v = 0.38;
      const PlatoonParams arrays = file.ResolvedModel();
      ASSERT_FALSE(arrays.identical());
      SolverOptions opt;
      opt.integrator = integrator;
      const auto times = SampleTimes(60.0, 3.0);
      const auto a = Sample(scalar, Scenario{}, times, opt);
      const auto b = Sample(arrays, Scenario{}, times, opt);
      EXPECT_EQ(a.z, b.z) << IntegratorName(integrator) << " order " << order;
      EXPECT_EQ(a.v, b.v) << IntegratorName(integrator) << " order " << order;
    }
  }
}

// Vehicles from a file and a spread, through the spec: trajectories against exp(M t) y0 of the
// per-vehicle matrix, every z_i, z_i' to 1e-7 (relative to max(1, |y|)) at rtol = atol = 1e-10.
TEST(VehicleSpecTest, FileAndSpreadTrajectoriesMatchTheMatrixExponential) {
  testing::TempDir dir;
  // Friction is drawn and listed at order 3 only (order 2 refuses it, it has no friction term).
  std::ofstream(dir.file("mix3.csv")) << "vehicle,friction,gv,rho_v\n3,2.6,12,0.45\n9,1.8,,0.42\n";
  std::ofstream(dir.file("mix2.csv")) << "vehicle,gv,rho_v\n3,12,0.45\n9,,0.42\n";
  for (int order : {2, 3}) {
    for (Integrator integrator : {Integrator::kRational, Integrator::kDopri5}) {
      SimulationSpec spec;
      SetField(spec, "n", "12");
      SetField(spec, "order", std::to_string(order));
      SetField(spec, "vehicle_params", dir.file(fmt::format("mix{}.csv", order)));
      SetField(spec, "spread",
               order == 3 ? "gx=0.2,gv=0.1,friction=0.1,rho_x=0.05" : "gx=0.2,gv=0.1,rho_x=0.05");
      SetField(spec, "seed", "5");
      const PlatoonParams p = spec.ResolvedModel();
      ASSERT_FALSE(p.identical());
      SolverOptions opt;
      opt.rtol = 1e-10;
      opt.atol = 1e-10;
      opt.integrator = integrator;
      const std::vector<double> times = {0.0, 1.3, 6.0, 20.0, 35.0};
      const auto samples = Sample(p, Scenario{}, times, opt);
      ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
      ASSERT_EQ(samples.result.stats.integrator, integrator);
      const std::vector<double> y0 = Scenario{}.InitialState(p);
      const Eigen::VectorXd y0v = Eigen::Map<const Eigen::VectorXd>(y0.data(), y0.size());
      const std::int64_t m = p.vehicles();
      for (std::size_t k = 0; k < times.size(); ++k) {
        const Eigen::VectorXd ref = ExpmSolution(p, y0v, times[k]);
        const double scale = std::max(1.0, ref.head(2 * m).cwiseAbs().maxCoeff());
        for (std::int64_t i = 0; i < m; ++i) {
          EXPECT_NEAR(samples.z[k][i], ref[i], 1e-7 * scale)
              << "order " << order << " " << IntegratorName(integrator) << " z_" << i;
          EXPECT_NEAR(samples.v[k][i], ref[m + i], 1e-7 * scale)
              << "order " << order << " " << IntegratorName(integrator) << " v_" << i;
        }
      }
    }
  }
}

// Friction at order 2 is refused where the user gives it (nonzero), with the field, the value and
// the rule; the model's default friction, a friction of 0 and a file's empty cells are not.
TEST(VehicleSpecTest, FrictionAtOrderTwoIsRefusedWhereTheUserGivesIt) {
  testing::TempDir dir;
  std::ofstream(dir.file("f.csv")) << "vehicle,friction,gx\n1,,1.1\n2,2.5,1.2\n";
  std::ofstream(dir.file("zero.csv")) << "vehicle,friction,gx\n1,0,1.1\n2,,1.2\n";
  const std::string rule =
      "order 2 is the double integrator, which has no friction term (friction is the viscous "
      "friction a of order 3), so it would be ignored: leave friction out (or 0), or give "
      "order 3";
  const auto error = [](const std::vector<std::pair<std::string, std::string>>& fields) {
    return ErrorOf([&] {
      SimulationSpec spec;
      SetField(spec, "n", "2");
      for (const auto& [name, value] : fields) SetField(spec, name, value);
      spec.ResolvedModel();
    });
  };
  EXPECT_EQ(error({{"order", "2"}, {"friction", "3"}}), "friction = 3 is invalid: " + rule);
  // The order may come after the friction (a scenario file's keys, Python's keywords).
  EXPECT_EQ(error({{"friction", "3"}, {"order", "2"}}), "friction = 3 is invalid: " + rule);
  EXPECT_EQ(error({{"order", "2"}, {"friction", "1,2"}}), "friction = 1,2 is invalid: " + rule);
  EXPECT_EQ(error({{"order", "2"}, {"vehicle_params", dir.file("f.csv")}}),
            fmt::format("vehicle_params = \"{}\" is invalid: vehicle 2 has friction 2.5, and {}",
                        dir.file("f.csv"), rule));
  EXPECT_EQ(error({{"order", "2"}, {"spread", "friction=0.1"}}),
            "spread = friction=0.1 is invalid: a friction spread draws frictions, and " + rule);
  for (const auto& fine : std::vector<std::vector<std::pair<std::string, std::string>>>{
           {{"order", "2"}},
           {{"order", "2"}, {"friction", "0"}},
           {{"order", "2"}, {"friction", "0,0"}},
           {{"order", "2"}, {"vehicle_params", dir.file("zero.csv")}},
           {{"order", "3"}, {"friction", "3"}, {"vehicle_params", dir.file("f.csv")}},
           {{"preset", "acc"}, {"order", "2"}, {"headway", "0"}, {"plant", "paper"}}}) {
    EXPECT_EQ(error(fine), "(no error)") << fine.back().first;
  }
}

}  // namespace
}  // namespace platoon
