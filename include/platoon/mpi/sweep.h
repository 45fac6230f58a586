#pragma once
// `platoon sweep --mpi`: the sweep of study/sweep.h on the ranks of an MPI job, into the
// same crash-safe CSV journal, written by rank 0 alone.

#include <functional>
#include <string>

#include "platoon/mpi/evaluator.h"
#include "platoon/mpi/session.h"
#include "platoon/study/sweep.h"

namespace platoon::mpi {

// RunSweep(spec, csv_path, resume, ...) of study/sweep.h with an MpiEvaluator, called on
// every rank with the same `spec` (collective). Rank 0 owns the CsvJournalSink: it appends
// each row as it arrives (flushed; a kill of any rank loses no point already written), and
// rewrites the file in grid order once it is complete, so the bytes are those of the
// threaded sweep for any rank and thread count; --resume works across rank counts and
// without MPI. When rank 0 cannot open the file (another sweep's file with --resume, say),
// every rank throws the same exception and no point is computed. `progress` and `stop` are
// used on rank 0 only. The outcome is rank 0's; on the other ranks only `workers` means
// anything.
SweepOutcome RunSweep(const Session& session, const SweepSpec& spec, const std::string& csv_path,
                      bool resume, const MpiEvaluatorOptions& options,
                      const std::function<void(const SweepProgress&)>& progress = {},
                      const std::function<bool()>& stop = {});

}  // namespace platoon::mpi
