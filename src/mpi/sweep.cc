#include "platoon/mpi/sweep.h"

#include <exception>
#include <stdexcept>
#include <string>

namespace platoon::mpi {
namespace {

void Broadcast(void* data, int count, MPI_Datatype type, MPI_Comm comm) {
  MPI_Request request;
  MPI_Ibcast(data, count, type, 0, comm, &request);
  WaitAsleep(request);
}

// How rank 0's Open ended, as broadcast to the other ranks.
enum OpenStatus : int { kOpened = 0, kInvalid = 1, kFailed = 2 };

// Rank 0's sink: the journal, whose Open tells every rank whether the sweep goes on.
class RootSink final : public ResultSink {
 public:
  RootSink(const Session& session, ResultSink& inner) : session_(session), inner_(inner) {}
  std::vector<bool> Open(const SweepLayout& layout) override {
    int status = kOpened;
    std::string message;
    std::exception_ptr error;
    std::vector<bool> done;
    try {
      done = inner_.Open(layout);
    } catch (const std::invalid_argument& e) {
      status = kInvalid;
      message = e.what();
      error = std::current_exception();
    } catch (const std::exception& e) {
      status = kFailed;
      message = e.what();
      error = std::current_exception();
    }
    Broadcast(&status, 1, MPI_INT, session_.comm());
    if (status != kOpened) {
      int length = static_cast<int>(message.size());
      Broadcast(&length, 1, MPI_INT, session_.comm());
      Broadcast(message.data(), length, MPI_CHAR, session_.comm());
      std::rethrow_exception(error);
    }
    return done;
  }
  void Add(const PointRow& row) override { inner_.Add(row); }
  void Close(bool complete) override { inner_.Close(complete); }

 private:
  const Session& session_;
  ResultSink& inner_;
};

// The other ranks' sink: rows go to rank 0, so nothing is kept; Open fails as rank 0's did.
class WorkerSink final : public ResultSink {
 public:
  explicit WorkerSink(const Session& session) : session_(session) {}
  std::vector<bool> Open(const SweepLayout& layout) override {
    int status = kOpened;
    Broadcast(&status, 1, MPI_INT, session_.comm());
    if (status != kOpened) {
      int length = 0;
      Broadcast(&length, 1, MPI_INT, session_.comm());
      std::string message(static_cast<std::size_t>(length), '\0');
      Broadcast(message.data(), length, MPI_CHAR, session_.comm());
      if (status == kInvalid) throw std::invalid_argument(message);
      throw std::runtime_error(message);
    }
    return std::vector<bool>(static_cast<std::size_t>(layout.plan.size()), false);
  }
  void Add(const PointRow&) override {}
  void Close(bool) override {}

 private:
  const Session& session_;
};

}  // namespace

SweepOutcome RunSweep(const Session& session, const SweepSpec& spec, const std::string& csv_path,
                      bool resume, const MpiEvaluatorOptions& options,
                      const std::function<void(const SweepProgress&)>& progress,
                      const std::function<bool()>& stop) {
  // Every rank checks the same spec; should one of them disagree, none waits for the others.
  std::exception_ptr invalid;
  try {
    options.Validate();
    spec.Validate();
  } catch (...) {
    invalid = std::current_exception();
  }
  session.Agree(invalid);
  MpiEvaluator evaluator(session, options);
  if (!session.root()) {
    WorkerSink sink(session);
    return platoon::RunSweep(spec, evaluator, sink);
  }
  CsvJournalSink journal(csv_path, resume);
  RootSink sink(session, journal);
  return platoon::RunSweep(spec, evaluator, sink, progress, stop);
}

}  // namespace platoon::mpi
