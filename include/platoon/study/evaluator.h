#pragma once
// Evaluators: who computes the points of a sweep. The sweep hands an evaluator the indices
// still to do and a task that computes one point; the evaluator runs the task wherever it
// likes (this thread, a thread pool, other processes) and passes each finished row back.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "platoon/study/metric_table.h"

namespace platoon {

// One evaluated point: its metric cells in the sweep's metric order, or why it failed.
struct PointRow {
  std::int64_t index = 0;
  std::vector<MetricCell> cells;
  std::string error;  // non-empty: the task threw this message and `cells` is empty
  bool failed() const { return !error.empty(); }
};

// Computes the metric cells of point `index`; may throw.
using PointTask = std::function<std::vector<MetricCell>(std::int64_t index)>;
// Takes one finished row; may throw (e.g. when its file cannot be written).
using RowHandler = std::function<void(PointRow&& row)>;
// Polled before each point starts; true asks that no further point start.
using StopRequest = std::function<bool()>;

// Runs `task` for point `index`: its cells, or the message of the exception it threw (every
// evaluator's way of turning a throwing point into a failed row).
PointRow RunPointTask(const PointTask& task, std::int64_t index);

// The contract of every evaluator's Evaluate(pending, task, deliver, stop):
//  - runs `task` once for each index in `pending`, in any order and place, and passes every
//    result to `deliver`, one call at a time (never two at once), on some thread;
//  - an exception from `task` fails only its point: the row carries the exception's message;
//  - `stop` (may be empty) is polled before each point and may be called from several
//    threads at once; once it returns true no further point starts, and the points under way
//    are finished and delivered;
//  - an exception from `deliver` starts no further point and is rethrown once the points under
//    way have finished (their rows are dropped);
//  - otherwise returns when every started point has been delivered.
// A distributed (MPI) evaluator fits the same contract: rank 0 runs Evaluate and hands out
// indices, every worker rank holds the same sweep and runs the same task, and sends back its
// row (cells as FormatCell text, restored exactly by ParseCell), which rank 0 delivers.
class SweepEvaluator {
 public:
  virtual ~SweepEvaluator() = default;
  virtual void Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                        const RowHandler& deliver, const StopRequest& stop) = 0;
  // How many points ran at once in the last Evaluate (0 before the first).
  virtual int workers() const = 0;
  // How many processes computed them.
  virtual int ranks() const { return 1; }
};

// Every point in the calling thread, in the order of `pending`.
class SerialEvaluator final : public SweepEvaluator {
 public:
  void Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                const RowHandler& deliver, const StopRequest& stop) override;
  int workers() const override { return workers_; }

 private:
  int workers_ = 0;
};

// A pool of threads taking the next pending point as each becomes free (dynamic scheduling:
// the points' costs differ widely). The calling thread is one of the workers.
class ThreadPoolEvaluator final : public SweepEvaluator {
 public:
  static constexpr int kMaxThreads = 256;

  // `threads` = 0: all hardware threads. Throws std::invalid_argument naming `threads` when
  // negative.
  explicit ThreadPoolEvaluator(int threads = 0);

  // The workers for `points` pending points: the requested threads, at most `points` and
  // kMaxThreads, at least 1.
  int WorkersFor(std::size_t points) const;

  // When the system refuses a thread, the pool goes on with the workers it has (at least the
  // calling thread).
  void Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                const RowHandler& deliver, const StopRequest& stop) override;
  int workers() const override { return workers_; }

 private:
  int threads_ = 0;
  int workers_ = 0;
};

}  // namespace platoon
