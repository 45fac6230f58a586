#include "platoon/common/csv_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_util.h"

namespace platoon {
namespace {

TEST(CsvTableTest, ReadsColumnsWithEmptyCellsAsNaN) {
  testing::TempDir dir;
  std::ofstream(dir.file("t.csv")) << "a,b,flag\n1,0.5,true\n2,,false\n";
  const CsvTable t = ReadCsvTable(dir.file("t.csv"));
  EXPECT_EQ(t.header, (std::vector<std::string>{"a", "b", "flag"}));
  const auto b = t.Column("b");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0], 0.5);
  EXPECT_TRUE(std::isnan(b[1]));
  EXPECT_EQ(t.rows[1][2], "false");
  EXPECT_THROW(t.Column("c"), std::invalid_argument);
  EXPECT_THROW(ReadCsvTable(dir.file("missing.csv")), std::invalid_argument);
  EXPECT_EQ(SplitCsvLine("x,,"), (std::vector<std::string>{"x", "", ""}));
}

}  // namespace
}  // namespace platoon
