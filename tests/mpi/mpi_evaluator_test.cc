// The MpiEvaluator's contract (study/evaluator.h) on every rank of an MPI job: CTest runs this
// program under mpirun with 3 ranks; each test is collective, rank 0 checks what it gets.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>

#include "platoon/mpi/evaluator.h"
#include "platoon/mpi/row_codec.h"

namespace platoon::mpi {
namespace {

const Session* g_session = nullptr;

std::vector<std::int64_t> Indices(std::int64_t n) {
  std::vector<std::int64_t> v(static_cast<std::size_t>(n));
  std::iota(v.begin(), v.end(), 0);
  return v;
}

// Cells of every kind; index 3 * k + 1 throws, as a failing point on whichever rank runs it.
std::vector<MetricCell> Task(std::int64_t index) {
  if (index % 3 == 1) throw std::runtime_error("point " + std::to_string(index) + " failed");
  return {MetricCell(0.1 * static_cast<double>(index)), MetricCell(index % 2 == 0),
          MetricCell(std::string("completed")), std::nullopt};
}

TEST(MpiRowCodecTest, RestoresEveryCellExactly) {
  WorkerReport report;
  report.stream = 7;
  report.wants_work = true;
  PointRow row;
  row.index = 123456789012;
  row.cells = {MetricCell(0.1),  MetricCell(1e-310), MetricCell(-2.5e300),
               MetricCell(true), MetricCell(false),  MetricCell(std::string("diverged")),
               std::nullopt};
  PointRow failed;
  failed.index = 3;
  failed.error = "no convergence, x = 1,2";
  report.rows = {row, failed};
  const WorkerReport back = DecodeReport(EncodeReport(report));
  EXPECT_EQ(back.stream, 7);
  EXPECT_TRUE(back.wants_work);
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[0].index, row.index);
  EXPECT_EQ(back.rows[0].cells, row.cells);  // doubles compared exactly
  EXPECT_EQ(back.rows[1].error, failed.error);
  EXPECT_TRUE(back.rows[1].cells.empty());
  EXPECT_THROW(DecodeReport(EncodeReport(report).substr(0, 20)), std::runtime_error);
}

TEST(MpiEvaluatorTest, DeliversEveryPointOnceAndRecordsFailures) {
  for (int threads : {1, 2}) {
    for (int chunk : {1, 64}) {
      MpiEvaluator evaluator(*g_session, {.threads = threads, .max_chunk = chunk});
      std::multiset<std::int64_t> seen;
      int failed = 0;
      evaluator.Evaluate(Indices(200), Task,
                         [&](PointRow&& row) {
                           seen.insert(row.index);
                           if (row.failed()) {
                             ++failed;
                             EXPECT_EQ(row.error, "point " + std::to_string(row.index) + " failed");
                           } else {
                             EXPECT_EQ(row.cells, Task(row.index));
                           }
                         },
                         {});
      if (g_session->root()) {
        EXPECT_EQ(seen.size(), 200u);
        EXPECT_EQ(std::set<std::int64_t>(seen.begin(), seen.end()).size(), 200u);
        EXPECT_EQ(failed, 67);  // 1, 4, ..., 199
        EXPECT_EQ(evaluator.workers(), threads * g_session->size());
        EXPECT_EQ(evaluator.ranks(), g_session->size());
      }
    }
  }
}

TEST(MpiEvaluatorTest, StopStartsNoFurtherPointAndEveryRankReturns) {
  MpiEvaluator evaluator(*g_session, {.threads = 1, .max_chunk = 4});
  std::atomic<int> delivered{0};
  const auto slow = [](std::int64_t index) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return std::vector<MetricCell>{MetricCell(static_cast<double>(index))};
  };
  evaluator.Evaluate(
      Indices(1000), slow, [&](PointRow&&) { ++delivered; }, [&] { return delivered >= 10; });
  if (g_session->root()) {
    EXPECT_GE(delivered.load(), 10);
    // At most the points under way when it stopped: one chunk per worker thread, one point
    // per rank-0 thread.
    EXPECT_LE(delivered.load(), 10 + 4 * g_session->size());
  }
}

TEST(MpiEvaluatorTest, AFailedDeliverIsRethrownOnRankZeroOnceEveryRankIsDone) {
  MpiEvaluator evaluator(*g_session, {.threads = 2, .max_chunk = 8});
  int delivered = 0;
  const auto deliver = [&](PointRow&&) {
    if (++delivered == 7) throw std::runtime_error("disk full");
  };
  const auto run = [&] { evaluator.Evaluate(Indices(300), Task, deliver, {}); };
  if (g_session->root()) {
    EXPECT_THROW(run(), std::runtime_error);
    EXPECT_EQ(delivered, 7);  // no row after the failed one
  } else {
    EXPECT_NO_THROW(run());
  }
}

TEST(MpiEvaluatorTest, NothingPendingReturnsAtOnce) {
  MpiEvaluator evaluator(*g_session, {.threads = 2});
  int delivered = 0;
  evaluator.Evaluate({}, Task, [&](PointRow&&) { ++delivered; }, {});
  EXPECT_EQ(delivered, 0);
}

TEST(MpiEvaluatorTest, RejectsBadOptions) {
  EXPECT_THROW(MpiEvaluator(*g_session, {.threads = -1}), std::invalid_argument);
  EXPECT_THROW(MpiEvaluator(*g_session, {.max_chunk = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace platoon::mpi

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const platoon::mpi::Session session;
  platoon::mpi::g_session = &session;
  // Rank 0 reports; the others' failures still count through the exit code.
  if (!session.root()) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int failed = RUN_ALL_TESTS();
  int any = 0;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, session.comm());
  return any;
}
