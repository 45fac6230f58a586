#include "platoon/study/result_sink.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "platoon/common/csv_table.h"
#include "platoon/common/input_file.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

// The text of a record written by an earlier run (without its final newlines), or none when
// there is no regular, readable file.
std::optional<std::string> ReadRegularFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string text = PlainText(
      std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
  if (!in && !in.eof()) return std::nullopt;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

// "gx = 6.2 (this sweep: 7)" for the first field in which two stamps differ.
std::string StampDifference(const std::string& recorded, const std::string& current) {
  const nlohmann::json old_fields = nlohmann::json::parse(recorded, nullptr, false).flatten();
  const nlohmann::json new_fields = nlohmann::json::parse(current, nullptr, false).flatten();
  if (!old_fields.is_object() || !new_fields.is_object()) return "another sweep's parameters";
  const auto name = [](std::string pointer) {
    std::replace(pointer.begin(), pointer.end(), '/', '.');
    return pointer.substr(1);
  };
  for (const auto& [key, value] : new_fields.items()) {
    const auto it = old_fields.find(key);
    if (it == old_fields.end())
      return fmt::format("no {} (this sweep: {})", name(key), value.dump());
    if (*it != value)
      return fmt::format("{} = {} (this sweep: {})", name(key), it->dump(), value.dump());
  }
  for (const auto& [key, value] : old_fields.items()) {
    if (!new_fields.contains(key))
      return fmt::format("{} = {} (this sweep: none)", name(key), value.dump());
  }
  return "another sweep's parameters";
}

// A file descriptor closed on scope exit (closing also releases its flock).
class Descriptor {
 public:
  explicit Descriptor(int fd = -1) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

std::string Quoted(const std::string& path) { return fmt::format("\"{}\"", path); }

// Takes the exclusive lock without waiting; false when another open file holds it.
bool TryLock(int fd) {
  while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    if (errno == EWOULDBLOCK) return false;
    return true;  // a file system without flock: no protection, but no reason to refuse
  }
  return true;
}

std::string ReadAll(int fd, const std::string& field, const std::string& path) {
  std::string content;
  char buffer[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n == 0) return content;
    if (n < 0) {
      if (errno == EINTR) continue;
      ThrowInvalid(field, Quoted(path), fmt::format("cannot be read ({})", std::strerror(errno)));
    }
    content.append(buffer, static_cast<std::size_t>(n));
  }
}

void WriteAll(int fd, const std::string& text, const std::string& path) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(
          EscapeControl(fmt::format("appending to \"{}\" failed: {}", path, std::strerror(errno))));
    }
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

std::vector<std::string> SweepLayout::Header() const {
  std::vector<std::string> header;
  for (const SweepAxis& a : plan.axes()) header.push_back(a.param);
  for (const Metric* m : metrics) header.emplace_back(m->name);
  return header;
}

CsvJournalSink::CsvJournalSink(std::string path, bool resume, std::string field)
    : path_(std::move(path)), field_(std::move(field)), resume_(resume) {}

CsvJournalSink::~CsvJournalSink() {
  if (journal_ >= 0) ::close(journal_);
  if (sums_ >= 0) ::close(sums_);
}

std::string StampPath(const std::string& csv_path) { return csv_path + ".sweep.json"; }
std::string SumsPath(const std::string& csv_path) { return csv_path + ".sweep.sums"; }
std::string JournalPath(const std::string& csv_path) { return csv_path + ".sweep.partial"; }

namespace {
constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;

std::uint64_t Fnv1a(std::uint64_t h, std::string_view text) {
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}
}  // namespace

std::string RowChecksum(std::string_view row) { return RowChecksum(row, kFnvOffset); }

std::string RowChecksum(std::string_view row, std::uint64_t seed) {
  return fmt::format("{:016x}", Fnv1a(seed, row));
}

std::uint64_t StampSeed(std::string_view stamp) {
  return Fnv1a(Fnv1a(kFnvOffset, stamp), "\n");
}

std::vector<bool> CsvJournalSink::Open(const SweepLayout& layout) {
  if (journal_ >= 0) throw std::logic_error("CsvJournalSink::Open called twice");
  plan_ = &layout.plan;
  seed_ = StampSeed(layout.stamp);
  const std::vector<std::string> header = layout.Header();
  header_ = fmt::format("{}", fmt::join(header, ","));
  const std::int64_t total = plan_->size();
  rows_.assign(static_cast<std::size_t>(total), std::string());
  std::vector<bool> done(static_cast<std::size_t>(total), false);
  const std::string journal_path = JournalPath(path_);

  // The CSV itself only ever receives a complete sweep (Close), so it must be writable now,
  // before any point is computed.
  { OutputFile probe(path_, field_); }
  // The journal there now: locked while it is read and replaced, so that a sweep still
  // writing it is not overwritten.
  Descriptor existing(::open(journal_path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  struct stat st {};
  const bool regular =
      existing.get() >= 0 && ::fstat(existing.get(), &st) == 0 && S_ISREG(st.st_mode);
  if (regular && !TryLock(existing.get())) {
    ThrowInvalid(field_, Quoted(path_),
                 "is being written by another sweep (its journal is locked)");
  }
  if (resume_) {
    // The rows come from the journal of an unfinished run, else from the finished CSV (a
    // grid that grew).
    Descriptor finished(regular ? -1 : ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
    const int open_error = errno;
    int source = existing.get();
    std::string source_path = journal_path;
    if (!regular) {
      if (finished.get() < 0 && open_error != ENOENT) {
        ThrowInvalid(field_, Quoted(path_),
                     fmt::format("cannot be read ({})", std::strerror(open_error)));
      }
      source = finished.get();
      source_path = path_;
    }
    if (source >= 0) {
      std::unordered_map<std::string, std::int64_t> index_of;
      index_of.reserve(static_cast<std::size_t>(total));
      for (std::int64_t i = 0; i < total; ++i) index_of.emplace(plan_->CoordinateKey(i), i);
      // A journal or CSV that went through an editor may have gained a BOM and CRLF line ends;
      // the rows and their checksums are those of the plain text.
      const std::string content = PlainText(ReadAll(source, field_, source_path));
      const std::size_t axes = plan_->axes().size();
      std::size_t pos = 0;
      bool first = true;
      while (pos < content.size()) {
        const auto nl = content.find('\n', pos);
        if (nl == std::string::npos) break;  // a torn last line: its point is computed again
        const std::string line = content.substr(pos, nl - pos);
        pos = nl + 1;
        if (first) {
          if (line != header_) {
            throw std::invalid_argument(EscapeControl(fmt::format(
                "resume = \"{}\" is invalid: its header \"{}\" is not this sweep's \"{}\"",
                source_path, line, header_)));
          }
          first = false;
          continue;
        }
        const std::vector<std::string> cells = SplitCsvLine(line);
        if (cells.size() != header.size()) continue;
        const std::vector<std::string> key_cells(
            cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(axes));
        const auto it = index_of.find(fmt::format("{}", fmt::join(key_cells, ",")));
        if (it == index_of.end()) {
          throw std::invalid_argument(EscapeControl(
              fmt::format("resume = \"{}\" is invalid: row \"{}\" is not a point of this sweep",
                          source_path, line)));
        }
        const auto i = static_cast<std::size_t>(it->second);
        done[i] = true;
        rows_[i] = line;
      }
    }
  }

  // The stamp recorded beside the journal decides whether its rows may be reused; it is
  // checked before anything is written.
  if (resume_ && !layout.stamp.empty() && std::find(done.begin(), done.end(), true) != done.end()) {
    const std::optional<std::string> recorded = ReadRegularFile(StampPath(path_));
    if (!recorded) {
      std::fill(done.begin(), done.end(), false);
      for (std::string& row : rows_) row.clear();
    } else if (*recorded != layout.stamp) {
      throw std::invalid_argument(EscapeControl(fmt::format(
          "resume = \"{}\" is invalid: its rows were computed with {}; resume only the same "
          "sweep, or write to another --out",
          path_, StampDifference(*recorded, layout.stamp))));
    }
  }
  // A row is kept only when its checksum, which covers this sweep's stamp, was recorded with
  // it: the rows and checksums of another sweep (copied, or left by a kill between the
  // renames below) do not match this stamp.
  if (resume_ && std::find(done.begin(), done.end(), true) != done.end()) {
    const std::optional<std::string> sums = ReadRegularFile(SumsPath(path_));
    std::unordered_set<std::string> recorded;
    if (sums) {
      for (std::size_t at = 0; at < sums->size();) {
        const std::size_t end = std::min(sums->find('\n', at), sums->size());
        recorded.insert(sums->substr(at, end - at));
        at = end + 1;
      }
    }
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (done[i] && !recorded.contains(RowChecksum(rows_[i], seed_))) {
        done[i] = false;
        rows_[i].clear();
      }
    }
  }
  // The stamp, the checksums of the kept rows, then the fresh journal: the header and the
  // kept rows, in grid order. Each replaces its file at once; a kill between two renames
  // leaves rows whose checksums do not cover the stamp then recorded, which the next resume
  // computes again. The CSV is not touched: an earlier complete result stays until this one
  // is complete.
  if (!layout.stamp.empty()) {
    OutputFile record(StampPath(path_), field_);
    record.stream() << layout.stamp << '\n';
    record.Commit();
  }
  {
    OutputFile sums(SumsPath(path_), field_);
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (done[i]) sums.stream() << RowChecksum(rows_[i], seed_) << '\n';
    }
    sums.Commit();
  }
  {
    OutputFile fresh(journal_path, field_);
    fresh.stream() << header_ << '\n';
    for (std::int64_t i = 0; i < total; ++i) {
      if (done[static_cast<std::size_t>(i)])
        fresh.stream() << rows_[static_cast<std::size_t>(i)] << '\n';
    }
    fresh.Commit();
  }
  Descriptor journal(::open(journal_path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC));
  if (journal.get() < 0) {
    throw std::runtime_error(EscapeControl(
        fmt::format("cannot append to \"{}\": {}", journal_path, std::strerror(errno))));
  }
  // Between the rename and the lock another sweep may have replaced or locked the new file;
  // then it is that sweep's, and this one stops.
  struct stat mine {
  }, now{};
  if (!TryLock(journal.get()) || ::fstat(journal.get(), &mine) != 0 ||
      ::stat(journal_path.c_str(), &now) != 0 || mine.st_dev != now.st_dev ||
      mine.st_ino != now.st_ino) {
    throw std::runtime_error(EscapeControl(
        fmt::format("\"{}\" was taken over by another sweep while this one opened it", path_)));
  }
  Descriptor sums(::open(SumsPath(path_).c_str(), O_WRONLY | O_APPEND | O_CLOEXEC));
  if (sums.get() < 0) {
    throw std::runtime_error(EscapeControl(
        fmt::format("cannot append to \"{}\": {}", SumsPath(path_), std::strerror(errno))));
  }
  journal_ = journal.release();
  sums_ = sums.release();
  return done;
}

void CsvJournalSink::Add(const PointRow& row) {
  if (journal_ < 0) throw std::logic_error("CsvJournalSink::Add before Open");
  std::string line = plan_->CoordinateKey(row.index);
  for (const MetricCell& cell : row.cells) {
    line += ',';
    line += FormatCell(cell);
  }
  WriteAll(journal_, line + '\n', JournalPath(path_));
  WriteAll(sums_, RowChecksum(line, seed_) + '\n', SumsPath(path_));
  rows_[static_cast<std::size_t>(row.index)] = std::move(line);
}

void CsvJournalSink::Close(bool complete) {
  if (journal_ < 0) return;
  Descriptor journal(journal_);  // the lock is held until the sorted file has replaced it
  journal_ = -1;
  Descriptor sums(sums_);  // the checksums stay valid: the sorted file has the same rows
  sums_ = -1;
  if (!complete) return;
  OutputFile sorted(path_, field_);
  sorted.stream() << header_ << '\n';
  for (const std::string& row : rows_) sorted.stream() << row << '\n';
  sorted.Commit();
  // A kill before this unlink leaves a complete journal, which a resume reuses whole.
  ::unlink(JournalPath(path_).c_str());
}

std::vector<bool> MemorySink::Open(const SweepLayout& layout) {
  const SweepPlan& plan = layout.plan;
  const auto total = static_cast<std::size_t>(plan.size());
  axes_ = plan.axes().size();
  columns_.clear();
  for (std::size_t k = 0; k < axes_; ++k) {
    SweepColumn c;
    c.name = plan.axes()[k].param;
    c.axis = true;
    c.numbers.resize(total);
    columns_.push_back(std::move(c));
  }
  std::vector<std::int64_t> positions;
  for (std::size_t i = 0; i < total; ++i) {
    positions = plan.Positions(static_cast<std::int64_t>(i));
    for (std::size_t k = 0; k < axes_; ++k)
      columns_[k].numbers[i] = plan.axes()[k].values[static_cast<std::size_t>(positions[k])];
  }
  for (const Metric* m : layout.metrics) {
    SweepColumn c;
    c.name = std::string(m->name);
    c.unit = std::string(m->unit);
    c.kind = m->kind;
    if (m->kind == MetricKind::kNumber) {
      c.numbers.assign(total, std::numeric_limits<double>::quiet_NaN());
    } else {
      c.texts.assign(total, std::string());
    }
    columns_.push_back(std::move(c));
  }
  finished_.assign(total, false);
  complete_ = false;
  return finished_;
}

void MemorySink::Add(const PointRow& row) {
  const auto i = static_cast<std::size_t>(row.index);
  for (std::size_t m = 0; m < row.cells.size(); ++m) {
    SweepColumn& c = columns_[axes_ + m];
    const MetricCell& cell = row.cells[m];
    if (c.kind == MetricKind::kNumber) {
      const double* x = cell ? std::get_if<double>(&*cell) : nullptr;
      c.numbers[i] = x ? *x : std::numeric_limits<double>::quiet_NaN();
    } else {
      c.texts[i] = FormatCell(cell);
    }
  }
  finished_[i] = true;
}

const SweepColumn& MemorySink::column(std::string_view name) const {
  for (const SweepColumn& c : columns_) {
    if (c.name == name) return c;
  }
  ThrowInvalid("column", fmt::format("\"{}\"", name), "is not a column of this sweep");
}

}  // namespace platoon
