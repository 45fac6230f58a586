// The cost of MpiEvaluator's scheduling per point: run under `mpirun -n 2` (see
// bench/mpi_sweep.sh). Rank 0 only serves (root_computes = false) and rank 1 computes every
// point, so rank 1's wall time over its own serial time for the same points is what the
// messages cost: a request per chunk and one message per row. Also with an empty task (the
// messages alone) and with chunks of one point (a request per point, the worst case). Each
// figure is the fastest of three rounds.

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "platoon/mpi/evaluator.h"
#include "platoon/mpi/row_codec.h"
#include "platoon/study/sweep.h"

namespace {

using platoon::MetricCell;
using platoon::PointRow;
using platoon::mpi::MpiEvaluator;
using platoon::mpi::MpiEvaluatorOptions;
using platoon::mpi::Session;

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Wall seconds of one Evaluate of every point (on rank 0; elsewhere 0).
double Distributed(const Session& session, const std::vector<std::int64_t>& points,
                   const platoon::PointTask& task, int max_chunk) {
  MpiEvaluatorOptions options;
  options.threads = 1;
  options.max_chunk = max_chunk;
  options.root_computes = false;
  MpiEvaluator evaluator(session, options);
  std::int64_t delivered = 0;
  MPI_Barrier(session.comm());
  const auto start = std::chrono::steady_clock::now();
  evaluator.Evaluate(points, task, [&](PointRow&&) { ++delivered; }, {});
  const double wall = Seconds(start);
  if (session.root() && delivered != static_cast<std::int64_t>(points.size())) {
    std::fprintf(stderr, "lost rows\n");
  }
  return wall;
}

}  // namespace

int main() {
  const Session session;
  if (session.size() != 2) {
    if (session.root()) std::fprintf(stderr, "run with mpirun -n 2\n");
    return 2;
  }
  constexpr std::int64_t kPoints = 1000;
  platoon::SweepSpec spec;
  spec.base.n = 10;
  spec.axes = {platoon::ParseSweepAxis("friction", fmt::format("1.4:2.8:{}", kPoints))};
  spec.Validate();
  const platoon::SweepPlan plan = spec.plan();
  const std::vector<const platoon::Metric*> metrics = platoon::SelectMetrics(spec.metrics);
  const platoon::PointTask point = [&](std::int64_t i) {
    return platoon::EvaluatePoint(plan.Params(i), metrics, spec.transient);
  };
  const platoon::PointTask empty = [](std::int64_t) {
    return std::vector<MetricCell>{MetricCell(1234.5678901234567), MetricCell(12.25),
                                   MetricCell(true)};
  };
  std::vector<std::int64_t> points(kPoints);
  for (std::int64_t i = 0; i < kPoints; ++i) points[static_cast<std::size_t>(i)] = i;

  // The worker's serial time for the same points, before and after (the machine's load).
  double serial = 0.0;
  const auto measure_serial = [&] {
    double s = 0.0;
    if (!session.root()) {
      const auto start = std::chrono::steady_clock::now();
      for (std::int64_t i : points) point(i);
      s = Seconds(start);
    }
    // Rank 0 waits asleep: a blocking MPI call would poll on the core rank 1 measures on.
    double max = 0.0;
    MPI_Request request;
    MPI_Iallreduce(&s, &max, 1, MPI_DOUBLE, MPI_MAX, session.comm(), &request);
    for (int done = 0; MPI_Test(&request, &done, MPI_STATUS_IGNORE), !done;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return max;
  };
  // The fastest of three rounds, alternating: robust to the load of a shared machine.
  double guided = 1e300, single = 1e300, messages = 1e300, messages_single = 1e300;
  serial = 1e300;
  for (int round = 0; round < 3; ++round) {
    serial = std::min(serial, measure_serial());
    guided = std::min(guided, Distributed(session, points, point, 64));
    single = std::min(single, Distributed(session, points, point, 1));
    messages = std::min(messages, Distributed(session, points, empty, 64));
    messages_single = std::min(messages_single, Distributed(session, points, empty, 1));
  }
  if (session.root()) {
    // Rank 0's own work per row, without the wait for messages: decode a worker's report
    // and append the row to a journal (a write system call per row), as MpiEvaluator and
    // CsvJournalSink do.
    std::vector<std::string> reports;
    for (std::int64_t i : points) {
      platoon::mpi::WorkerReport report;
      report.rows.push_back(platoon::RunPointTask(point, i));
      reports.push_back(platoon::mpi::EncodeReport(report));
    }
    const std::string path =
        (std::filesystem::temp_directory_path() / fmt::format("bench_mpi_{}.csv", ::getpid()))
            .string();
    double root_per_row = 0.0;
    {
      platoon::CsvJournalSink sink(path, false);
      sink.Open(platoon::SweepLayout{plan, metrics});
      const auto start = std::chrono::steady_clock::now();
      for (const std::string& bytes : reports) {
        sink.Add(platoon::mpi::DecodeReport(bytes).rows.front());
      }
      root_per_row = Seconds(start) / static_cast<double>(kPoints);
      sink.Close(true);
    }
    std::filesystem::remove(path);
    fmt::print("rank 0 per row (decode + journal append): {:.1f} us\n", root_per_row * 1e6);
    const double per = 1e3 / static_cast<double>(kPoints);
    fmt::print("{} points at N = 10, rank 1 computes, rank 0 serves\n", kPoints);
    fmt::print("serial on rank 1:              {:.3f} ms/point\n", serial * per);
    fmt::print("MPI, guided chunks (<= 64):    {:.3f} ms/point, overhead {:+.3f} ms/point\n",
               guided * per, (guided - serial) * per);
    fmt::print("MPI, chunks of 1 point:        {:.3f} ms/point, overhead {:+.3f} ms/point\n",
               single * per, (single - serial) * per);
    fmt::print("empty task, guided chunks:     {:.3f} ms/point (messages alone)\n", messages * per);
    fmt::print("empty task, chunks of 1 point: {:.3f} ms/point (messages alone)\n",
               messages_single * per);
  }
  return 0;
}
