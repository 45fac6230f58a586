#pragma once
// The MPI process behind `platoon sweep --mpi`: MPI_Init on construction, MPI_Finalize on
// destruction, and the few collective steps a sweep takes around its evaluator. Nothing here
// runs unless a Session is made, so a plain sweep never initializes MPI.

#include <mpi.h>

#include <exception>

namespace platoon::mpi {

// Completes a non-blocking MPI operation, sleeping between tests: Open MPI's blocking calls
// poll at full speed, which takes a core from the ranks still computing.
void WaitAsleep(MPI_Request& request);

class Session {
 public:
  // Initializes MPI asking for MPI_THREAD_SERIALIZED (a worker's threads send their own rows,
  // one call at a time) and duplicates MPI_COMM_WORLD for the sweep's messages. Throws
  // std::runtime_error when MPI is already initialized or fails to start.
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // The ranks on this rank's node (those sharing its memory), this one included.
  int node_ranks() const { return node_ranks_; }
  // Whether several threads may call MPI, one at a time; otherwise each rank has one thread
  // that talks to the others.
  bool serialized() const { return serialized_; }
  MPI_Comm comm() const { return comm_; }

  // A step that must succeed on every rank before any rank goes on (collective): rethrows
  // `local` where it is set; where it is not, throws std::runtime_error when another rank's
  // is. Ranks that all parse the same command line fail alike, so rank 0 names the error.
  void Agree(std::exception_ptr local) const;
  // Rank 0's `value` on every rank (collective).
  int Broadcast(int value) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  int node_ranks_ = 1;
  bool serialized_ = false;
  MPI_Comm comm_ = MPI_COMM_NULL;
};

}  // namespace platoon::mpi
