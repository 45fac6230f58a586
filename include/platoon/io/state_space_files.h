#pragma once
// The exported state space (model/state_space.h) as files other tools read:
//   MatrixMarket: one coordinate real general matrix per file (1-based indices, shortest
//     round-trip numbers), as scipy.io.mmread, MATLAB's mmread and Julia's MatrixMarket read it;
//   npz: a zip (stored, no compression) of .npy arrays (format 1.0, little-endian), written
//     without numpy: for each matrix M of A, B, C, D the triplets M_row, M_col (int64), M_data
//     (float64) and M_shape (int64, 2), and the names states, inputs, outputs (unicode) and
//     output_vehicles (int64). scipy.sparse.coo_matrix((d["A_data"], (d["A_row"],
//     d["A_col"])), shape=d["A_shape"]) rebuilds A from d = numpy.load(path).

#include <ostream>
#include <string>
#include <string_view>

#include "platoon/model/state_space.h"

namespace platoon {

// `comment` is written as one % line after the banner (newlines replaced by blanks).
void WriteMatrixMarket(std::ostream& os, const SparseTriplets& m, std::string_view comment);

// The whole archive; throws std::invalid_argument (field "n") when it would exceed the 4 GiB of
// a zip without the zip64 extension.
void WriteStateSpaceNpz(std::ostream& os, const StateSpace& ss);

// The bytes of one .npy file: exposed for the tests.
std::string NpyFloat64(const std::vector<double>& values);
std::string NpyInt64(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape);
std::string NpyUnicode(const std::vector<std::string>& values);

}  // namespace platoon
