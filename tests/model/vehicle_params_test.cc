#include "platoon/model/vehicle_params.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "test_util.h"

namespace platoon {
namespace {

// The message of the std::invalid_argument that `f` throws ("" if none).
template <class F>
std::string Rejection(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SplitMix64Test, MatchesTheReferenceVectors) {
  // Vigna's splitmix64.c: seed 1234567 (the vector of Java's SplittableRandom tests) and 0.
  SplitMix64 a(1234567);
  for (std::uint64_t expected :
       {6457827717110365317ULL, 3203168211198807973ULL, 9817491932198370423ULL,
        4593380528125082431ULL, 16408922859458223821ULL}) {
    EXPECT_EQ(a.Next(), expected);
  }
  SplitMix64 b(0);
  EXPECT_EQ(b.Next(), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(b.Next(), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(b.Next(), 0x06C45D188009454FULL);
}

TEST(SplitMix64Test, UnitIntervalIsTheTop53BitsExactly) {
  EXPECT_EQ(UnitInterval(0), 0.0);
  EXPECT_EQ(UnitInterval(~0ULL), 1.0 - 0x1.0p-53);
  EXPECT_EQ(UnitInterval(1ULL << 63), 0.5);
  EXPECT_EQ(UnitInterval((1ULL << 11) - 1), 0.0);  // the low 11 bits are dropped
}

TEST(VehicleSpreadTest, KnownSeedGivesTheRegressionVector) {
  // Computed outside the library (Python, exact rational fma rounded once) from the documented
  // recipe; the same doubles on every platform and standard library.
  PlatoonParams p;
  p.n = 3;
  p.rho_v = 0.4;
  VehicleSpread s;
  s[VehicleParam::kGx] = 0.1;
  s[VehicleParam::kFriction] = 0.2;
  s[VehicleParam::kRhoV] = 0.5;
  const VehicleArrays a = SpreadVehicles(p, s, 42);
  EXPECT_EQ(a.gx, (std::vector<double>{6.8035219513733045, 5.9627415901259395, 6.208369411056016}));
  EXPECT_EQ(a.friction,
            (std::vector<double>{1.8746335376789387, 2.364597380905395, 1.9890796290253348}));
  EXPECT_TRUE(a.gv.empty());
  EXPECT_TRUE(a.rho_x.empty());
  const VehicleArrays b = SpreadVehicles(p, s, 7);
  EXPECT_EQ(b.rho_v,
            (std::vector<double>{0.49103368387272134, 0.557967391231509, 0.27665589434335164}));
}

TEST(VehicleSpreadTest, SameSeedSameParametersAndStreamsAreIndependent) {
  PlatoonParams p;
  p.n = 50;
  VehicleSpread s;
  s[VehicleParam::kGx] = 0.1;
  const VehicleArrays a = SpreadVehicles(p, s, 9);
  EXPECT_EQ(SpreadVehicles(p, s, 9).gx, a.gx);
  EXPECT_NE(SpreadVehicles(p, s, 10).gx, a.gx);
  // Spreading another parameter too leaves gx's draw as it was.
  VehicleSpread both = s;
  both[VehicleParam::kGv] = 0.3;
  both[VehicleParam::kRhoX] = 0.2;
  EXPECT_EQ(SpreadVehicles(p, both, 9).gx, a.gx);
  // Vehicles 1..N of a platoon are the first N of a larger one.
  PlatoonParams big = p;
  big.n = 80;
  const VehicleArrays c = SpreadVehicles(big, s, 9);
  EXPECT_EQ(std::vector<double>(c.gx.begin(), c.gx.begin() + 50), a.gx);
}

TEST(VehicleSpreadTest, DrawsStayInTheirBoundsAroundTheNominalValues) {
  PlatoonParams p;
  p.n = 4000;
  p.rho_x = 0.9;
  p.per_vehicle.gv.assign(4000, 0.0);
  for (std::size_t k = 0; k < 4000; ++k) p.per_vehicle.gv[k] = 5.0 + 0.001 * static_cast<double>(k);
  VehicleSpread s;
  for (VehicleParam q : kVehicleParams) s[q] = 0.3;
  const VehicleArrays a = SpreadVehicles(p, s, 123);
  double mean = 0, lo = 2, hi = 0;
  for (std::size_t k = 0; k < 4000; ++k) {
    const double gv = p.per_vehicle.gv[k];
    EXPECT_GE(a.gv[k], gv * 0.7);
    EXPECT_LE(a.gv[k], gv * 1.3);
    EXPECT_GE(a.gx[k], 6.2 * 0.7);
    EXPECT_LE(a.gx[k], 6.2 * 1.3);
    EXPECT_GE(a.rho_x[k], 0.9 * 0.7);
    EXPECT_LE(a.rho_x[k], 1.0);  // clipped: 0.9 x 1.3 > 1
    const double f = a.gx[k] / 6.2;
    mean += f / 4000;
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  EXPECT_NEAR(mean, 1.0, 0.01);  // uniform: standard error 0.3 / sqrt(3 * 4000) = 0.003
  EXPECT_LT(lo, 0.71);           // the draws fill the interval
  EXPECT_GT(hi, 1.29);
  int clipped = 0;
  for (double r : a.rho_x) clipped += r == 1.0;
  EXPECT_GT(clipped, 0);
}

TEST(VehicleSpreadTest, ZeroSpreadChangesNothingAndOutOfRangeIsRejected) {
  PlatoonParams p;
  p.n = 5;
  EXPECT_TRUE(SpreadVehicles(p, VehicleSpread{}, 3).empty());
  VehicleVariation v;
  v.seed = 77;
  const PlatoonParams same = ResolveVehicles(p, v);
  EXPECT_TRUE(same.per_vehicle.empty());
  EXPECT_TRUE(same.identical());
  for (double bad : {1.0, -0.1, std::nan("")}) {
    VehicleSpread s;
    s[VehicleParam::kGv] = bad;
    const std::string msg = Rejection([&] { SpreadVehicles(p, s, 1); });
    EXPECT_NE(msg.find("spread = gv="), std::string::npos) << msg;
    EXPECT_NE(msg.find("[0, 1)"), std::string::npos) << msg;
  }
}

TEST(VehicleTableTest, ListedCellsReplaceNominalValuesOthersKeepThem) {
  const VehicleTable t =
      ParseVehicleTable("cars.csv", "vehicle, gx ,rho_v\r\n\n2,7.5,0.45\n4,,0.3\n");
  ASSERT_EQ(t.columns.size(), 2u);
  ASSERT_EQ(t.rows.size(), 2u);
  PlatoonParams p;
  p.n = 5;
  p.per_vehicle.rho_v = {0.1, 0.2, 0.3, 0.4, 0.5};
  VehicleVariation v;
  v.table = t;
  const PlatoonParams r = ResolveVehicles(p, v);
  EXPECT_EQ(r.per_vehicle.gx, (std::vector<double>{6.2, 7.5, 6.2, 6.2, 6.2}));
  EXPECT_EQ(r.per_vehicle.rho_v, (std::vector<double>{0.1, 0.45, 0.3, 0.3, 0.5}));
  EXPECT_TRUE(r.per_vehicle.gv.empty());
  // The spread is drawn around the table's values.
  v.spread[VehicleParam::kGx] = 0.1;
  const PlatoonParams d = ResolveVehicles(p, v);
  EXPECT_EQ(d.per_vehicle.gx, SpreadVehicles(r, v.spread, 0).gx);
  EXPECT_LE(d.per_vehicle.gx[1], 7.5 * 1.1);
  EXPECT_GE(d.per_vehicle.gx[1], 7.5 * 0.9);
}

TEST(VehicleTableTest, BadTablesNameTheFileLineColumnAndRule) {
  const auto parse = [](const std::string& text) {
    return Rejection([&] { ParseVehicleTable("f.csv", text); });
  };
  const struct {
    std::string text, expected;
  } cases[] = {
      {"vehicle,gx\n0,6\n", "vehicle_params (f.csv, line 2, column vehicle) = \"0\" is invalid"},
      {"vehicle,gx\n1.5,6\n", "column vehicle) = \"1.5\" is invalid: must be a follower"},
      {"vehicle,gain\n1,6\n", "(f.csv, line 1, column 2) = \"gain\" is invalid: unknown column"},
      {"vehicle,gx,gx\n1,6,6\n", "\"gx\" is invalid: the column is repeated"},
      {"vehicle,gx\n1,6\n1,7\n",
       "line 3, column vehicle) = 1 is invalid: vehicle 1 is listed twice"},
      {"vehicle,gx\n1,six\n", "(f.csv, line 2, column gx) = \"six\" is invalid: must be a number"},
      {"vehicle,rho_x\n1,1.5\n", "(f.csv, line 2, column rho_x) = 1.5 is invalid"},
      {"vehicle,gx\n1,6,7\n", "(f.csv, line 2) = \"1,6,7\" is invalid: must have 2 cells"},
      {"car,gx\n", "(f.csv, line 1, column 1) = \"car\" is invalid"},
      {"vehicle\n1\n", "must name at least one of"},
      {"vehicle,gx\n1,inf\n", "column gx) = inf is invalid"},
      {"", "vehicle_params = \"f.csv\" is invalid: the file is empty"},
  };
  for (const auto& c : cases) {
    const std::string msg = parse(c.text);
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.text << " -> " << msg;
  }
  // Negative gains and frictions are numbers the model accepts (PlatoonParams::Validate).
  EXPECT_EQ(parse("vehicle,gx,friction\n1,-1,-0.5\n"), "");

  PlatoonParams p;
  p.n = 3;
  VehicleVariation v;
  v.table = ParseVehicleTable("f.csv", "vehicle,gv\n2,9\n4,9\n");
  EXPECT_EQ(Rejection([&] { ResolveVehicles(p, v); }),
            "vehicle_params (f.csv, line 3) = 4 is invalid: must be a follower 1..N = 1..3");
  p.n = 4;
  EXPECT_EQ(Rejection([&] { ResolveVehicles(p, v); }), "");
}

// Issue 28: a UTF-8 BOM became part of the header's first cell ("the header must start with
// "vehicle""), and a NUL in a cell cut the message off at the NUL.
TEST(VehicleTableTest, BomAndCrlfAreReadAndControlCharactersShownEscaped) {
  const VehicleTable t = ParseVehicleTable("w.csv", "\xef\xbb\xbfvehicle,gx\r\n2,7.5\r\n");
  ASSERT_EQ(t.columns.size(), 1u);
  EXPECT_EQ(t.columns[0], VehicleParam::kGx);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0].vehicle, 2);
  EXPECT_EQ(t.rows[0].values[0], 7.5);
  const std::string msg =
      Rejection([] { ParseVehicleTable("n.csv", std::string("vehicle,gx\n1,7\0junk\n", 19)); });
  EXPECT_EQ(msg,
            "vehicle_params (n.csv, line 2, column gx) = \"7\\x00junk\" is invalid: must be a "
            "number");
}

// Issue 28: every row was compared with every row before it (a repeated vehicle), so 2e5 rows
// took 9 s and 1e5 rows 2.3 s. Linear now, 2e5 rows in about 0.1 s; the bound of 3 s leaves
// room for a loaded machine and the sanitizers, and quadratic parsing cannot meet it. A repeat
// far down the table is still named with both lines.
TEST(VehicleTableTest, ManyRowsParseInLinearTime) {
  std::string text = "vehicle,gx,gv\n";
  constexpr int kRows = 200000;
  for (int i = 1; i <= kRows; ++i)
    text += std::to_string(i) + ",6." + std::to_string(i % 10) + ",9\n";
  const auto start = std::chrono::steady_clock::now();
  const VehicleTable t = ParseVehicleTable("big.csv", text);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(t.rows.size(), static_cast<std::size_t>(kRows));
  EXPECT_EQ(t.rows.back().vehicle, kRows);
  EXPECT_LT(seconds, 3.0);
  text += "17,1,1\n";
  EXPECT_EQ(Rejection([&] { ParseVehicleTable("big.csv", text); }),
            "vehicle_params (big.csv, line 200002, column vehicle) = 17 is invalid: vehicle 17 "
            "is listed twice (also on line 18)");
}

}  // namespace
}  // namespace platoon
