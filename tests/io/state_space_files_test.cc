// The state-space files (io/state_space_files.h) byte by byte: .npy headers (numpy's format
// 1.0: magic, 64-byte aligned dict), the zip records of the npz, and MatrixMarket text. That
// numpy and scipy read them back is python/tests/test_state_space.py.

#include "platoon/io/state_space_files.h"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

namespace platoon {
namespace {

std::uint32_t Read32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

TEST(StateSpaceFilesTest, NpyHeaderIsAlignedAndDescribesTheArray) {
  const std::string f = NpyFloat64({1.0, -2.5});
  ASSERT_EQ(f.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header =
      static_cast<unsigned char>(f[8]) | (static_cast<unsigned char>(f[9]) << 8);
  EXPECT_EQ((10 + header) % 64, 0u);
  EXPECT_EQ(f[10 + header - 1], '\n');
  EXPECT_NE(f.find("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }"), std::string::npos);
  EXPECT_EQ(f.size(), 10 + header + 16);
  double second = 0.0;
  std::memcpy(&second, f.data() + 10 + header + 8, 8);
  EXPECT_EQ(second, -2.5);
  EXPECT_NE(NpyInt64({4, 1}, {2}).find("'<i8'"), std::string::npos);
  const std::string u = NpyUnicode({"z_1", "e_10"});
  EXPECT_NE(u.find("'descr': '<U4'"), std::string::npos);
  EXPECT_EQ(u.size() % 4, 0u);  // 2 x 4 UTF-32 code units after a 64-byte header
  EXPECT_EQ(Read32(u, u.size() - 16), static_cast<std::uint32_t>('e'));
}

TEST(StateSpaceFilesTest, NpzHasOneStoredMemberPerArray) {
  StateSpaceRequest request;
  PlatoonParams p;
  p.n = 3;
  const StateSpace ss = AssembleStateSpace(p, request);
  std::ostringstream os;
  WriteStateSpaceNpz(os, ss);
  const std::string zip = os.str();
  EXPECT_EQ(Read32(zip, 0), 0x04034b50u);  // a local file header first
  const std::size_t end = zip.size() - 22;
  ASSERT_EQ(Read32(zip, end), 0x06054b50u);  // the end of central directory record last
  const auto members = static_cast<unsigned char>(zip[end + 10]);
  EXPECT_EQ(members, 4u * 4u + 4u);  // row, col, data, shape of A, B, C, D; the names
  EXPECT_NE(zip.find("A_data.npy"), std::string::npos);
  EXPECT_NE(zip.find("output_vehicles.npy"), std::string::npos);
  std::ostringstream again;
  WriteStateSpaceNpz(again, ss);
  EXPECT_EQ(again.str(), zip);  // no time stamps: equal inputs give equal files
}

TEST(StateSpaceFilesTest, MatrixMarketIsOneBasedCoordinateText) {
  SparseTriplets m;
  m.rows = 2;
  m.cols = 3;
  m.row = {0, 1};
  m.col = {2, 0};
  m.value = {0.1, -4.0};
  std::ostringstream os;
  WriteMatrixMarket(os, m, "two\nlines");
  EXPECT_EQ(os.str(),
            "%%MatrixMarket matrix coordinate real general\n% two lines\n2 3 2\n1 3 0.1\n2 1 -4\n");
}

}  // namespace
}  // namespace platoon
