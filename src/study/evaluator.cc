#include "platoon/study/evaluator.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "platoon/common/validation.h"

namespace platoon {

PointRow RunPointTask(const PointTask& task, std::int64_t index) {
  PointRow row;
  row.index = index;
  try {
    row.cells = task(index);
    return row;
  } catch (const std::exception& e) {
    row.error = e.what();
  } catch (...) {
  }
  row.cells.clear();
  if (row.error.empty()) row.error = "unknown error";
  return row;
}

void SerialEvaluator::Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                               const RowHandler& deliver, const StopRequest& stop) {
  workers_ = 1;
  for (std::int64_t index : pending) {
    if (stop && stop()) return;
    deliver(RunPointTask(task, index));
  }
}

ThreadPoolEvaluator::ThreadPoolEvaluator(int threads) : threads_(threads) {
  if (threads < 0) ThrowInvalid("threads", threads, "must be >= 0 (0: all cores)");
}

int ThreadPoolEvaluator::WorkersFor(std::size_t points) const {
  std::size_t n = threads_ > 0 ? static_cast<std::size_t>(threads_)
                               : std::max(1u, std::thread::hardware_concurrency());
  n = std::min({n, points, static_cast<std::size_t>(kMaxThreads)});
  return static_cast<int>(std::max<std::size_t>(n, 1));
}

void ThreadPoolEvaluator::Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                                   const RowHandler& deliver, const StopRequest& stop) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> halt{false};
  std::mutex mutex;  // one deliver at a time; guards `failure`
  std::exception_ptr failure;
  // Never throws: an exception must not unwind past the threads still running.
  const auto work = [&]() noexcept {
    try {
      while (!halt.load()) {
        if (stop && stop()) {
          halt = true;
          return;
        }
        const std::size_t k = next.fetch_add(1);
        if (k >= pending.size()) return;
        PointRow row = RunPointTask(task, pending[k]);
        const std::lock_guard<std::mutex> lock(mutex);
        if (failure) return;
        try {
          deliver(std::move(row));
        } catch (...) {
          failure = std::current_exception();  // under the lock: no row is delivered after it
          halt = true;
          return;
        }
      }
    } catch (...) {
      halt = true;
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  const int wanted = WorkersFor(pending.size());
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(wanted));
  for (int t = 1; t < wanted; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::exception&) {
      break;  // no more threads to be had: the ones running (and this one) do the work
    }
  }
  workers_ = 1 + static_cast<int>(pool.size());
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace platoon
