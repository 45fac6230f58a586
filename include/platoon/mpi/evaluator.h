#pragma once
// The sweep's points on the ranks of an MPI job, by dynamic scheduling: rank 0 hands out
// chunks of the pending indices as workers ask for them (the points' costs differ widely:
// a diverged run stops early, E grows with N), and collects every row.

#include <cstdint>
#include <vector>

#include "platoon/mpi/session.h"
#include "platoon/study/evaluator.h"

namespace platoon::mpi {

struct MpiEvaluatorOptions {
  // Threads per rank; 0: this node's hardware threads shared among its ranks (at least 1).
  int threads = 0;
  // The most points one request takes. A worker asks for a chunk of about
  // remaining / (2 * all threads) points (guided self-scheduling: large chunks early, single
  // points at the end), so rank 0 answers few requests; each row is still sent as soon as it
  // is finished.
  int max_chunk = 64;
  // Rank 0 computes points with its threads beside serving the others (a job of one rank
  // always does).
  bool root_computes = true;

  // Throws std::invalid_argument naming `threads` (< 0) or `max_chunk` (< 1).
  void Validate() const;
};

// SweepEvaluator's contract on every rank of `session` together: Evaluate is collective.
// Rank 0 runs the sweep's Evaluate (its `pending`, `deliver` and `stop` count); the other
// ranks hold the same sweep and call Evaluate with the same task, ignore the rest and return
// when rank 0 is done. On rank 0:
//  - its own threads take single points; each worker thread asks for a chunk, sends each row
//    when it is finished and asks again after the chunk's last point;
//  - `deliver` is called for every row, one call at a time, by the thread that got it;
//  - once `stop` returns true (polled before each point rank 0 starts or hands out), rank 0
//    tells the workers to halt: they start no further point and finish the ones under way;
//  - a point that throws on any rank is a failed row; an exception from `deliver` halts the
//    job the same way and is rethrown on rank 0 once every rank is done.
// A rank that cannot go on with the messages (a malformed message, no memory) aborts the
// job (MPI_Abort): the others would otherwise wait for it forever.
class MpiEvaluator final : public SweepEvaluator {
 public:
  // Throws std::invalid_argument (MpiEvaluatorOptions::Validate).
  MpiEvaluator(const Session& session, MpiEvaluatorOptions options = {});

  void Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                const RowHandler& deliver, const StopRequest& stop) override;
  // On rank 0: the threads of all ranks that computed points; elsewhere: this rank's.
  int workers() const override { return workers_; }
  int ranks() const override { return session_.size(); }
  // The threads this rank computes with (MpiEvaluatorOptions::threads resolved).
  int threads() const;

 private:
  const Session& session_;
  MpiEvaluatorOptions options_;
  int workers_ = 0;
};

}  // namespace platoon::mpi
