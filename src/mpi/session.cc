#include "platoon/mpi/session.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace platoon::mpi {

void WaitAsleep(MPI_Request& request) {
  auto pause = std::chrono::microseconds(20);
  for (int done = 0; MPI_Test(&request, &done, MPI_STATUS_IGNORE), !done;) {
    std::this_thread::sleep_for(pause);
    pause = std::min(2 * pause, std::chrono::microseconds(1000));
  }
}

Session::Session() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) throw std::runtime_error("MPI is already initialized in this process");
  int provided = MPI_THREAD_SINGLE;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed");
  }
  serialized_ = provided >= MPI_THREAD_SERIALIZED;
  MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  MPI_Comm node = MPI_COMM_NULL;
  MPI_Comm_split_type(comm_, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
  if (node != MPI_COMM_NULL) {
    MPI_Comm_size(node, &node_ranks_);
    MPI_Comm_free(&node);
  }
}

Session::~Session() {
  if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
  MPI_Finalize();
}

void Session::Agree(std::exception_ptr local) const {
  const int mine = local ? 1 : 0;
  int any = 0;
  MPI_Request request;
  MPI_Iallreduce(&mine, &any, 1, MPI_INT, MPI_MAX, comm_, &request);
  WaitAsleep(request);
  if (local) std::rethrow_exception(local);
  if (any) throw std::runtime_error("another rank of the MPI job rejected the sweep");
}

int Session::Broadcast(int value) const {
  MPI_Request request;
  MPI_Ibcast(&value, 1, MPI_INT, 0, comm_, &request);
  WaitAsleep(request);
  return value;
}

}  // namespace platoon::mpi
