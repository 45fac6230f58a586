#include "platoon/study/evaluator.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <thread>

#include "platoon/study/sweep.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

std::vector<std::int64_t> Range(std::int64_t n) {
  std::vector<std::int64_t> v(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = i;
  return v;
}

// A task whose cell is the index itself, throwing at index 3.
std::vector<MetricCell> IndexOrThrow(std::int64_t i) {
  if (i == 3) throw std::runtime_error("point 3 is broken");
  return {static_cast<double>(i)};
}

std::vector<std::unique_ptr<SweepEvaluator>> Evaluators() {
  std::vector<std::unique_ptr<SweepEvaluator>> e;
  e.push_back(std::make_unique<SerialEvaluator>());
  e.push_back(std::make_unique<ThreadPoolEvaluator>(1));
  e.push_back(std::make_unique<ThreadPoolEvaluator>(3));
  return e;
}

// Every index is delivered once, with its own cells; a throwing task fails only its point; no
// two deliveries overlap.
TEST(SweepEvaluatorTest, DeliversEveryPointOnceAndIsolatesAFailure) {
  for (const auto& evaluator : Evaluators()) {
    std::vector<int> seen(20, 0);
    std::atomic<int> inside{0};
    bool overlapped = false;
    std::string failure;
    evaluator->Evaluate(Range(20), IndexOrThrow,
                        [&](PointRow&& row) {
                          if (inside.fetch_add(1) != 0) overlapped = true;
                          ++seen[static_cast<std::size_t>(row.index)];
                          if (row.failed()) {
                            failure = row.error;
                            EXPECT_TRUE(row.cells.empty());
                          } else {
                            EXPECT_EQ(std::get<double>(*row.cells.at(0)),
                                      static_cast<double>(row.index));
                          }
                          std::this_thread::yield();
                          inside.fetch_sub(1);
                        },
                        {});
    EXPECT_EQ(seen, std::vector<int>(20, 1));
    EXPECT_EQ(failure, "point 3 is broken");
    EXPECT_FALSE(overlapped);
  }
}

TEST(SweepEvaluatorTest, StopStartsNoFurtherPoint) {
  SerialEvaluator serial;
  int polls = 0, delivered = 0;
  serial.Evaluate(
      Range(10), IndexOrThrow, [&](PointRow&&) { ++delivered; }, [&] { return polls++ >= 2; });
  EXPECT_EQ(delivered, 2);
  ThreadPoolEvaluator pool(3);
  std::atomic<int> started{0};
  std::atomic<int> rows{0};
  pool.Evaluate(
      Range(100),
      [&](std::int64_t) {
        ++started;
        return std::vector<MetricCell>{};
      },
      [&](PointRow&&) { ++rows; }, [] { return true; });
  EXPECT_EQ(started.load(), 0);
  EXPECT_EQ(rows.load(), 0);
}

TEST(SweepEvaluatorTest, DeliveryFailureStopsAndIsRethrown) {
  for (const auto& evaluator : Evaluators()) {
    std::atomic<int> delivered{0};
    try {
      evaluator->Evaluate(
          Range(1000), [](std::int64_t) { return std::vector<MetricCell>{}; },
          [&](PointRow&&) {
            ++delivered;
            throw std::runtime_error("disk full");
          },
          {});
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "disk full");
    }
    EXPECT_EQ(delivered.load(), 1);
  }
}

TEST(SweepEvaluatorTest, ThreadPoolCapsItsWorkers) {
  EXPECT_EQ(ThreadPoolEvaluator(8).WorkersFor(3), 3);
  EXPECT_EQ(ThreadPoolEvaluator(8).WorkersFor(0), 1);
  EXPECT_EQ(ThreadPoolEvaluator(100000).WorkersFor(1000000), ThreadPoolEvaluator::kMaxThreads);
  const int all = ThreadPoolEvaluator(0).WorkersFor(1000);
  EXPECT_GE(all, 1);
  EXPECT_LE(all, ThreadPoolEvaluator::kMaxThreads);
  EXPECT_THROW(ThreadPoolEvaluator(-1), std::invalid_argument);
  ThreadPoolEvaluator pool(4);
  pool.Evaluate(Range(2), IndexOrThrow, [](PointRow&&) {}, {});
  EXPECT_EQ(pool.workers(), 2);
}

SweepSpec EvaluatorSweep() {
  SweepSpec s;
  s.base.n = 12;
  s.axes = {ParseSweepAxis("friction", "1.6:2.4:3"), ParseSweepAxis("rho_v", "0.38,0.42")};
  s.metrics = {"total_abs_error", "half_period", "stable", "c_plus", "status"};
  return s;
}

// The CSV's bytes do not depend on the number of threads (the rows finish in different
// orders; the final file is in grid order).
TEST(SweepEvaluatorTest, CsvIsByteIdenticalForOneTwoAndThreeThreads) {
  testing::TempDir dir;
  SweepSpec s = EvaluatorSweep();
  std::vector<std::string> csv;
  for (int threads : {1, 2, 3}) {
    s.threads = threads;
    const std::string path = dir.file(fmt::format("t{}.csv", threads));
    const SweepOutcome o = RunSweep(s, path, false);
    EXPECT_EQ(o.workers, threads);
    EXPECT_TRUE(o.complete());
    csv.push_back(testing::Slurp(path));
  }
  EXPECT_EQ(csv[0], csv[1]);
  EXPECT_EQ(csv[0], csv[2]);
  EXPECT_EQ(std::count(csv[0].begin(), csv[0].end(), '\n'), 7);
}

}  // namespace
}  // namespace platoon
