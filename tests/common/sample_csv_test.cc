#include "platoon/common/sample_csv.h"

#include <gtest/gtest.h>

#include <fstream>

#include "platoon/common/input_file.h"
#include "test_util.h"

namespace platoon {
namespace {

using testing::ErrorOf;

TEST(SampleCsvTest, ReadsTheNamedColumnWithBlankLinesAndCrlf) {
  testing::TempDir dir;
  std::ofstream(dir.file("s.csv")) << "\xEF\xBB\xBFt, x\r\n0,1.5\r\n\r\n2, -3\r\n";
  const SampleCsv csv = ReadSampleCsv("f", dir.file("s.csv"), {"v", "x"}, "samples");
  EXPECT_EQ(csv.column, "x");
  EXPECT_EQ(csv.t, (std::vector<double>{0.0, 2.0}));
  EXPECT_EQ(csv.value, (std::vector<double>{1.5, -3.0}));
  // The file is an input of the run, which no output may overwrite.
  EXPECT_TRUE(RecordedInputAt(dir.file("s.csv")).has_value());
  ForgetInputs();
}

TEST(SampleCsvTest, ValueColumnKeepsItsOrder) {
  testing::TempDir dir;
  std::ofstream(dir.file("w.csv")) << "omega\n0.5\n0.1\n\n2\n";
  EXPECT_EQ(ReadValueCsv("omega_file", dir.file("w.csv"), "omega"),
            (std::vector<double>{0.5, 0.1, 2.0}));
  std::ofstream(dir.file("bad.csv")) << "omega\n0.5\ninf\n";
  EXPECT_EQ(ErrorOf([&] { ReadValueCsv("omega_file", dir.file("bad.csv"), "omega"); }),
            "omega_file = \"" + dir.file("bad.csv") +
                "\" is invalid: line 3, column \"omega\": inf must be finite");
  ForgetInputs();
}

TEST(SampleCsvTest, EmptyFileAndMissingCellsAreRefused) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    std::ofstream(dir.file("e.csv")) << text;
    return ErrorOf([&] { ReadSampleCsv("f", dir.file("e.csv"), {"d"}, "force samples"); });
  };
  const std::string name = "f = \"" + dir.file("e.csv") + "\" is invalid: ";
  EXPECT_EQ(error(""), name + "is empty: it needs a header t,<column> and at least 2 rows");
  EXPECT_EQ(error("t,d\n0,\n1,2\n"), name + "line 2, column \"d\": \"\" must be a number");
  EXPECT_EQ(error("t,d\n0\n"), name + "line 2, column \"\": must hold 2 cells (t,d), not 1");
  ForgetInputs();
}

}  // namespace
}  // namespace platoon
