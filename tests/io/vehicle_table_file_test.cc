// The --vehicle-params file (io/vehicle_table_file.h): read, or refused before parsing.

#include "platoon/io/vehicle_table_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace platoon {
namespace {

using testing::ErrorOf;

TEST(VehicleTableTest, UnreadableOrNonRegularFilesAreRejected) {
  testing::TempDir dir;
  EXPECT_NE(ErrorOf([&] {
              ReadVehicleTable(dir.file("missing.csv"));
            }).find("is invalid: cannot be read"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ReadVehicleTable(dir.path().string());
            }).find("is invalid: is not a regular file"),
            std::string::npos);
  std::ofstream(dir.file("ok.csv")) << "vehicle,friction\n3,1.5\n";
  const VehicleTable t = ReadVehicleTable(dir.file("ok.csv"));
  EXPECT_EQ(t.source, dir.file("ok.csv"));
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0].vehicle, 3);
  EXPECT_EQ(t.rows[0].values, (std::vector<double>{1.5}));
}

}  // namespace
}  // namespace platoon
