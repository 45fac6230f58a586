#pragma once
// Result sinks: where the rows of a sweep go. The crash-safe CSV journal (the file behind
// `platoon sweep --out`) and an in-memory table of columns (for bindings to other languages).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/study/evaluator.h"
#include "platoon/study/metric_table.h"
#include "platoon/study/sweep_plan.h"

namespace platoon {

// What a sweep stores: one column per axis (the coordinates), then one per metric.
// The references stay valid until the sink's Close().
struct SweepLayout {
  const SweepPlan& plan;
  const std::vector<const Metric*>& metrics;
  // Everything besides the coordinates that decides a row's values (SweepStamp): the base
  // model, the per-vehicle variation, the transient and solver options, as JSON text. Empty:
  // not recorded.
  std::string stamp = {};

  // The axis parameters, then the metric names.
  std::vector<std::string> Header() const;
};

class ResultSink {
 public:
  virtual ~ResultSink() = default;
  // Called once, before any row. Returns, per point index, whether the sink already holds the
  // point's row (a resumed file); those points are not computed again. When the sink cannot
  // take this sweep it throws and leaves what it found unchanged.
  virtual std::vector<bool> Open(const SweepLayout& layout) = 0;
  // One successfully computed point, in any order; never two calls at once.
  virtual void Add(const PointRow& row) = 0;
  // Called once after the last row; `complete`: every point of the grid has its row.
  virtual void Close(bool complete) = 0;
};

// "<csv>.sweep.json", the record of the sweep's stamp.
std::string StampPath(const std::string& csv_path);
// "<csv>.sweep.sums", the checksums of the journal's rows.
std::string SumsPath(const std::string& csv_path);
// "<csv>.sweep.partial", the journal of a sweep that has not finished.
std::string JournalPath(const std::string& csv_path);
// The 64-bit FNV-1a hash of a row's text (without its newline), as 16 hex digits: it catches
// any accidental change; it is no defence against someone who rewrites both files.
std::string RowChecksum(std::string_view row);
// The same hash continued from `seed` (the FNV-1a state after some prefix), so that
// RowChecksum(row, StampSeed(stamp)) == RowChecksum(stamp + "\n" + row): the checksum of a
// row computed under `stamp`.
std::string RowChecksum(std::string_view row, std::uint64_t seed);
std::uint64_t StampSeed(std::string_view stamp);

// The CSV file of a sweep, kept crash-safe by a journal beside it, "<path>.sweep.partial"
// (JournalPath):
//  - Open writes the header (and, with `resume`, the finished rows found) to a fresh journal
//    that atomically replaces the old one; `path` itself is not touched, so a complete CSV
//    there stays until this sweep is complete;
//  - Add appends the row to the journal and hands it to the system at once, so killing the
//    process loses no finished point (at worst a torn last line, which a resume drops);
//  - Close(true) writes `path` atomically in grid order, so its bytes do not depend on the
//    order in which the points finished (thread count, evaluator), and removes the journal.
//    Close(false) leaves the journal for a resume.
// With `resume` the rows of the journal (or, without one, of a finished `path`) are kept when
// they belong to this sweep; a file with another header, or a row that is not a point of this
// grid, throws std::invalid_argument naming `field` and leaves the files alone.
// The layout's stamp is kept beside the journal in "<path>.sweep.json" (StampPath), written
// before the journal. A resume whose recorded stamp differs (another --gx, --order,
// --error-rtol, spread, ...) throws std::invalid_argument naming the first differing field
// with both values, since its rows were computed for another sweep; a journal without a stamp
// cannot be verified, so its rows are computed again. The grid itself may grow between runs:
// rows of points that are still in it are kept.
// While open, the journal holds an exclusive lock (flock): a second sweep into the same file,
// from this process or another, is refused with std::invalid_argument instead of interleaving
// its rows. Temporary files are unique (OutputFile), so sweeps writing beside each other in
// one directory do not collide.
// Each row is verifiable on its own: "<path>.sweep.sums" (SumsPath) holds one checksum line per
// row written, appended after the row: RowChecksum of the stamp and the row's exact text, so
// a checksum is valid only for the sweep whose stamp is recorded. A resume keeps only rows
// whose checksum is recorded, so a row whose values were altered, that was cut at a field
// boundary with its newline kept, or that was computed by another sweep (the rows and
// checksums of another sweep copied beside this stamp, or left by a kill between Open's
// renames) is computed again; so is every row of a journal without the record.

class CsvJournalSink final : public ResultSink {
 public:
  CsvJournalSink(std::string path, bool resume, std::string field = "out");
  ~CsvJournalSink() override;
  CsvJournalSink(const CsvJournalSink&) = delete;
  CsvJournalSink& operator=(const CsvJournalSink&) = delete;

  std::vector<bool> Open(const SweepLayout& layout) override;
  // Throws std::runtime_error when the row cannot be appended.
  void Add(const PointRow& row) override;
  void Close(bool complete) override;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string field_;
  bool resume_ = false;
  const SweepPlan* plan_ = nullptr;
  std::string header_;
  std::vector<std::string> rows_;  // the finished lines by point index, without '\n'
  int journal_ = -1;               // the open, locked file the rows are appended to
  int sums_ = -1;                  // the open file their checksums are appended to
  std::uint64_t seed_ = 0;         // StampSeed of the layout's stamp
};

// One column of a MemorySink.
struct SweepColumn {
  std::string name;  // the CSV header's
  std::string unit;  // the metric's unit; empty for an axis
  MetricKind kind = MetricKind::kNumber;
  bool axis = false;
  // kNumber (and every axis): one value per point in grid order, NaN where the cell is empty.
  std::vector<double> numbers;
  // kFlag and kText: the CSV cell of each point ("true", "false", a word, or "" where empty).
  std::vector<std::string> texts;
};

// The sweep's table in memory, in grid order: the same cells as the CSV, by column.
// Points that were not computed (an interrupted or failed sweep) have empty metric cells and
// finished() false.
class MemorySink final : public ResultSink {
 public:
  std::vector<bool> Open(const SweepLayout& layout) override;
  void Add(const PointRow& row) override;
  void Close(bool complete) override { complete_ = complete; }

  const std::vector<SweepColumn>& columns() const { return columns_; }
  // The first column called `name`; throws std::invalid_argument when there is none.
  const SweepColumn& column(std::string_view name) const;
  const std::vector<bool>& finished() const { return finished_; }
  std::int64_t size() const { return static_cast<std::int64_t>(finished_.size()); }
  bool complete() const { return complete_; }

 private:
  std::size_t axes_ = 0;
  std::vector<SweepColumn> columns_;
  std::vector<bool> finished_;
  bool complete_ = false;
};

}  // namespace platoon
