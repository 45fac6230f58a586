#include "platoon/mpi/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <latch>
#include <mutex>
#include <thread>

#include "platoon/common/validation.h"
#include "platoon/mpi/row_codec.h"

namespace platoon::mpi {
namespace {

// Worker thread -> rank 0: a WorkerReport.
constexpr int kTagReport = 1;
// Rank 0 -> worker rank, exactly once per Evaluate: start no further point. Sent early on a
// halt, otherwise once all the rank's threads are done, so that no message is left over.
constexpr int kTagHalt = 2;
// Rank 0 -> worker rank, at the start of each Evaluate: a worker done with the last one
// waits for it, so that its first request cannot reach rank 0 while rank 0 still serves the
// last Evaluate.
constexpr int kTagStart = 3;
// Rank 0 -> worker thread `stream`: its next chunk of indices (none: it is done).
constexpr int kTagWork = 16;

// Waiting without spinning: the ranks share their cores with the points being computed, and
// Open MPI's blocking calls poll at full speed. The longest pause bounds the extra latency of
// a request (rank 0's answer, a worker's next chunk) to a fraction of a millisecond.
class Backoff {
 public:
  void Reset() { pause_us_ = 0; }
  void Pause() {
    if (pause_us_ == 0) {
      std::this_thread::yield();
      pause_us_ = kFirstUs;
      return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(pause_us_));
    pause_us_ = std::min(2 * pause_us_, kLongestUs);
  }

 private:
  static constexpr int kFirstUs = 10;
  static constexpr int kLongestUs = 200;
  int pause_us_ = 0;
};

[[noreturn]] void AbortJob(MPI_Comm comm) {
  MPI_Abort(comm, 1);
  std::terminate();  // MPI_Abort does not return
}

// Receives rank 0's empty message `tag` if it is there.
bool Poll(MPI_Comm comm, int tag) {
  int flag = 0;
  MPI_Iprobe(0, tag, comm, &flag, MPI_STATUS_IGNORE);
  if (flag) MPI_Recv(nullptr, 0, MPI_BYTE, 0, tag, comm, MPI_STATUS_IGNORE);
  return flag != 0;
}

// Waits for rank 0's empty message `tag` (without spinning).
void WaitFor(MPI_Comm comm, int tag) {
  Backoff backoff;
  while (!Poll(comm, tag)) backoff.Pause();
}

// What the threads of a worker rank share.
struct WorkerRank {
  MPI_Comm comm = MPI_COMM_NULL;
  int max_chunk = 1;
  std::mutex mpi;  // MPI_THREAD_SERIALIZED: one call at a time
  std::atomic<bool> halted{false};

  // Under `mpi`.
  void PollHalt() {
    if (Poll(comm, kTagHalt)) halted = true;
  }
};

// One worker thread: asks for a chunk, computes it point by point (sending each row at once,
// so that rank 0 journals it at once), asks again with the chunk's last row, until rank 0
// answers with no points.
void RunStream(WorkerRank& rank, int stream, const PointTask& task) {
  std::vector<std::int64_t> chunk(static_cast<std::size_t>(rank.max_chunk));
  MPI_Request reply = MPI_REQUEST_NULL;
  const auto send = [&](WorkerReport&& report) {
    report.stream = stream;
    const std::string bytes = EncodeReport(report);
    const std::lock_guard<std::mutex> lock(rank.mpi);
    if (report.wants_work) {
      MPI_Irecv(chunk.data(), rank.max_chunk, MPI_INT64_T, 0, kTagWork + stream, rank.comm, &reply);
    }
    MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kTagReport, rank.comm);
  };
  const auto receive = [&] {
    Backoff backoff;
    while (true) {
      {
        const std::lock_guard<std::mutex> lock(rank.mpi);
        int done = 0;
        MPI_Status status;
        MPI_Test(&reply, &done, &status);
        if (done) {
          int count = 0;
          MPI_Get_count(&status, MPI_INT64_T, &count);
          return count;
        }
      }
      backoff.Pause();
    }
  };
  const auto ask = [] {
    WorkerReport report;
    report.wants_work = true;
    return report;
  };
  send(ask());
  while (const int n = receive()) {
    for (int k = 0; k < n; ++k) {
      bool halted = rank.halted;
      if (!halted) {
        const std::lock_guard<std::mutex> lock(rank.mpi);
        rank.PollHalt();
        halted = rank.halted;
      }
      if (halted) {
        send(ask());  // the rest of the chunk is not started
        break;
      }
      WorkerReport report;
      report.wants_work = k == n - 1;
      report.rows.push_back(RunPointTask(task, chunk[static_cast<std::size_t>(k)]));
      send(std::move(report));
    }
  }
}

}  // namespace

void MpiEvaluatorOptions::Validate() const {
  if (threads < 0) ThrowInvalid("threads", threads, "must be >= 0 (0: all cores)");
  if (max_chunk < 1) ThrowInvalid("max_chunk", max_chunk, "must be >= 1");
}

MpiEvaluator::MpiEvaluator(const Session& session, MpiEvaluatorOptions options)
    : session_(session), options_(options) {
  options_.Validate();
}

int MpiEvaluator::threads() const {
  int n = options_.threads;
  if (n == 0) {
    n = static_cast<int>(std::thread::hardware_concurrency()) / std::max(1, session_.node_ranks());
  }
  return std::clamp(n, 1, ThreadPoolEvaluator::kMaxThreads);
}

void MpiEvaluator::Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                            const RowHandler& deliver, const StopRequest& stop) {
  const MPI_Comm comm = session_.comm();
  const int size = session_.size();

  if (!session_.root()) {
    // A worker ignores `pending`, `deliver` and `stop`: rank 0 decides what runs and when to
    // halt (a signal to this rank alone changes nothing).
    WaitFor(comm, kTagStart);
    WorkerRank rank;
    rank.comm = comm;
    rank.max_chunk = options_.max_chunk;
    const int wanted = session_.serialized() ? threads() : 1;
    std::latch start(1);
    std::vector<std::thread> pool;
    const auto stream = [&](int s) noexcept {
      start.wait();
      try {
        RunStream(rank, s, task);
      } catch (...) {
        AbortJob(comm);
      }
    };
    for (int s = 1; s < wanted; ++s) {
      try {
        pool.emplace_back(stream, s);
      } catch (const std::exception&) {
        break;  // the system refuses a thread: the ones running do the work
      }
    }
    int streams = 1 + static_cast<int>(pool.size());
    workers_ = streams;
    MPI_Gather(&streams, 1, MPI_INT, nullptr, 0, MPI_INT, 0, comm);
    start.count_down();
    stream(0);
    for (std::thread& t : pool) t.join();
    if (!rank.halted) WaitFor(comm, kTagHalt);
    return;
  }

  // Rank 0. The threads of every rank, gathered before any point is handed out.
  for (int r = 1; r < size; ++r) MPI_Send(nullptr, 0, MPI_BYTE, r, kTagStart, comm);
  std::vector<int> streams(static_cast<std::size_t>(size), 0);
  const int zero = 0;
  MPI_Gather(&zero, 1, MPI_INT, streams.data(), 1, MPI_INT, 0, comm);
  int remote = 0;
  for (int r = 1; r < size; ++r) remote += streams[static_cast<std::size_t>(r)];
  const bool computes = options_.root_computes || size == 1;
  const int local = computes ? static_cast<int>(std::min<std::size_t>(
                                   threads(), std::max<std::size_t>(pending.size(), 1)))
                             : 0;

  std::mutex schedule;  // guards `next`
  std::size_t next = 0;
  std::atomic<bool> halt{false};
  std::mutex delivering;  // one deliver at a time; guards `failure`
  std::exception_ptr failure;
  const auto poll_stop = [&] {
    if (halt) return true;
    if (stop && stop()) halt = true;
    return halt.load();
  };
  const auto hand_in = [&](PointRow&& row) {
    const std::lock_guard<std::mutex> lock(delivering);
    if (failure) return;  // after a failed deliver, rows are dropped
    try {
      deliver(std::move(row));
    } catch (...) {
      failure = std::current_exception();
      halt = true;
    }
  };
  // Rank 0's own threads take single points: they need no message.
  const auto work = [&]() noexcept {
    try {
      while (!poll_stop()) {
        std::size_t k;
        {
          const std::lock_guard<std::mutex> lock(schedule);
          if (next >= pending.size()) return;
          k = next++;
        }
        hand_in(RunPointTask(task, pending[k]));
      }
    } catch (...) {
      halt = true;
      const std::lock_guard<std::mutex> lock(delivering);
      if (!failure) failure = std::current_exception();
    }
  };

  std::vector<std::thread> pool;
  const int spawn = remote > 0 ? local : local - 1;  // alone, this thread computes too
  for (int t = 0; t < spawn; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::exception&) {
      break;
    }
  }
  const int local_running = static_cast<int>(pool.size()) + (remote > 0 ? 0 : 1);
  const int all_threads = local_running + remote;
  workers_ = all_threads;

  if (remote == 0) {
    work();
  } else {
    try {
      std::vector<int> open(static_cast<std::size_t>(size), 0);  // streams not yet done
      std::vector<bool> halt_sent(static_cast<std::size_t>(size), false);
      for (int r = 1; r < size; ++r) open[static_cast<std::size_t>(r)] = streams[r];
      const auto send_halt = [&](int r) {
        if (halt_sent[static_cast<std::size_t>(r)]) return;
        MPI_Send(nullptr, 0, MPI_BYTE, r, kTagHalt, comm);
        halt_sent[static_cast<std::size_t>(r)] = true;
      };
      std::vector<std::int64_t> chunk;
      std::string bytes;
      Backoff backoff;
      bool halting = false;
      int done = 0;
      while (done < remote) {
        if (!halting && poll_stop()) {
          halting = true;
          for (int r = 1; r < size; ++r) send_halt(r);
        }
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, kTagReport, comm, &flag, &status);
        if (!flag) {
          backoff.Pause();
          continue;
        }
        backoff.Reset();
        int length = 0;
        MPI_Get_count(&status, MPI_BYTE, &length);
        bytes.resize(static_cast<std::size_t>(length));
        const int source = status.MPI_SOURCE;
        MPI_Recv(bytes.data(), length, MPI_BYTE, source, kTagReport, comm, MPI_STATUS_IGNORE);
        WorkerReport report = DecodeReport(bytes);
        for (PointRow& row : report.rows) hand_in(std::move(row));
        if (!report.wants_work) continue;
        chunk.clear();
        if (!poll_stop()) {
          const std::lock_guard<std::mutex> lock(schedule);
          const std::size_t left = pending.size() - next;
          const std::size_t guided = (left + 2 * all_threads - 1) / (2 * all_threads);
          const std::size_t n =
              std::min(left, std::clamp<std::size_t>(guided, 1, options_.max_chunk));
          chunk.assign(pending.begin() + static_cast<std::ptrdiff_t>(next),
                       pending.begin() + static_cast<std::ptrdiff_t>(next + n));
          next += n;
        }
        MPI_Send(chunk.data(), static_cast<int>(chunk.size()), MPI_INT64_T, source,
                 kTagWork + report.stream, comm);
        if (chunk.empty()) {
          ++done;
          if (--open[static_cast<std::size_t>(source)] == 0) send_halt(source);
        }
      }
    } catch (...) {
      AbortJob(comm);
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace platoon::mpi
