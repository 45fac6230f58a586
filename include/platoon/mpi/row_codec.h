#pragma once
// The bytes of a worker's message to rank 0: the rows it finished, as FormatCell text with
// each cell's kind, which ParseCell restores exactly (a number is written as the shortest
// text that parses back to the same double), so a row computed on any rank writes the same
// CSV line. All ranks run the same binary on one kind of machine (native byte order).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/study/evaluator.h"

namespace platoon::mpi {

struct WorkerReport {
  int stream = 0;           // the sending thread on its rank (the tag of the reply)
  bool wants_work = false;  // it has no points left (or was halted) and asks for more
  std::vector<PointRow> rows;
};

std::string EncodeReport(const WorkerReport& report);
// Throws std::runtime_error for bytes that EncodeReport did not write.
WorkerReport DecodeReport(std::string_view bytes);

}  // namespace platoon::mpi
