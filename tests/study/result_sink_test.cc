#include "platoon/study/result_sink.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "platoon/common/csv_table.h"
#include "platoon/common/output_file.h"
#include "platoon/study/sweep.h"
#include "test_util.h"

namespace platoon {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Numbers, flags, words and empty cells (rho_x = 0.4 has no critical friction; the run
// at a = 0.5 diverges, so it has no E).
SweepSpec MixedSweep() {
  SweepSpec s;
  s.base.n = 8;
  s.axes = {ParseSweepAxis("friction", "0.5,2"), ParseSweepAxis("rho_x", "0.4,0.5")};
  s.metrics = {"total_abs_error", "stable", "status", "c_plus", "critical_friction", "converged"};
  return s;
}

TEST(MemorySinkTest, HoldsTheSameCellsAsTheCsv) {
  testing::TempDir dir;
  const SweepSpec s = MixedSweep();
  RunSweep(s, dir.file("s.csv"), false);
  const CsvTable csv = ReadCsvTable(dir.file("s.csv"));
  SerialEvaluator serial;
  MemorySink memory;
  const SweepOutcome o = RunSweep(s, serial, memory);
  EXPECT_TRUE(o.complete());
  EXPECT_TRUE(memory.complete());
  ASSERT_EQ(memory.size(), 4);
  ASSERT_EQ(memory.columns().size(), csv.header.size());
  bool some_empty = false;
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    const SweepColumn& col = memory.columns()[c];
    EXPECT_EQ(col.name, csv.header[c]);
    EXPECT_EQ(&memory.column(col.name), &col);
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
      SCOPED_TRACE(fmt::format("{} row {}", col.name, r));
      const std::string& cell = csv.rows[r][c];
      some_empty |= cell.empty();
      if (col.axis || col.kind == MetricKind::kNumber) {
        ASSERT_EQ(col.numbers.size(), csv.rows.size());
        if (cell.empty()) {
          EXPECT_TRUE(std::isnan(col.numbers[r]));
        } else {
          EXPECT_EQ(col.numbers[r], std::strtod(cell.c_str(), nullptr));
        }
      } else {
        EXPECT_EQ(col.texts.at(r), cell);
      }
    }
  }
  EXPECT_TRUE(some_empty);
  EXPECT_EQ(memory.column("status").texts[0], "diverged");
  EXPECT_EQ(memory.column("critical_friction").unit, "1/s");
  EXPECT_THROW(memory.column("speed"), std::invalid_argument);
}

// A kill can leave the journal ending inside a row; resuming drops that row, computes it and
// the rest, and ends with the bytes of the uninterrupted sweep.
TEST(CsvJournalSinkTest, ResumeAfterAKillMidRowGivesIdenticalBytes) {
  testing::TempDir dir;
  SweepSpec s = MixedSweep();
  s.axes.push_back(ParseSweepAxis("n", "6,9"));
  s.threads = 1;
  RunSweep(s, dir.file("full.csv"), false);
  const std::string full = testing::Slurp(dir.file("full.csv"));

  s.threads = 2;
  std::atomic<int> started{0};
  const SweepOutcome part =
      RunSweep(s, dir.file("part.csv"), false, {}, [&] { return started++ >= 3; });
  EXPECT_TRUE(part.interrupted);
  std::string journal = testing::Slurp(JournalPath(dir.file("part.csv")));
  const auto rows = std::count(journal.begin(), journal.end(), '\n') - 1;
  ASSERT_GE(rows, 2);
  // Cut the last row in the middle.
  const auto last = journal.rfind('\n', journal.size() - 2);
  journal.resize(last + 1 + (journal.size() - last) / 2);
  std::ofstream(JournalPath(dir.file("part.csv")), std::ios::binary | std::ios::trunc) << journal;

  s.threads = 3;
  const SweepOutcome resumed = RunSweep(s, dir.file("part.csv"), true);
  EXPECT_EQ(resumed.reused, rows - 1);
  EXPECT_EQ(resumed.computed, 8 - (rows - 1));
  EXPECT_TRUE(resumed.complete());
  EXPECT_EQ(testing::Slurp(dir.file("part.csv")), full);
  // No temporary file is left; each journal keeps its record of the sweep's parameters.
  EXPECT_EQ(Names(dir.path()),
            (std::vector<std::string>{"full.csv", "full.csv.sweep.json", "full.csv.sweep.sums",
                                      "part.csv", "part.csv.sweep.json", "part.csv.sweep.sums"}));
}

// The sweep that replaces MixedSweep's file in the tests below: the same grid, another gain,
// so that every row differs.
SweepSpec OtherGainSweep() {
  SweepSpec s = MixedSweep();
  s.base.gx = 7.0;
  return s;
}

struct Killed {};

// A kill at every rename of a sweep started over another sweep's complete CSV (fresh, or
// resuming its own interrupted journal), then a resume: no row of the other sweep is reused,
// and the result is the bytes of the uninterrupted sweep.
TEST(CsvJournalSinkTest, KillAtEveryRenameNeverReusesAnotherSweepsRows) {
  testing::TempDir dir;
  RunSweep(OtherGainSweep(), dir.file("reference.csv"), false);
  const std::string reference = testing::Slurp(dir.file("reference.csv"));
  for (const bool after_interruption : {false, true}) {
    int kill_at = 1;
    for (;; ++kill_at) {
      SCOPED_TRACE(fmt::format("killed at rename {}, after an interruption: {}", kill_at,
                               after_interruption));
      const std::string csv = dir.file(fmt::format("s{}{}.csv", kill_at, after_interruption));
      RunSweep(MixedSweep(), csv, false);
      if (after_interruption) {
        int started = 0;
        ASSERT_TRUE(
            RunSweep(OtherGainSweep(), csv, false, {}, [&] { return started++ >= 2; }).interrupted);
      }
      int renames = 0;
      OutputFile::commit_hook = [&](const std::string&) {
        if (++renames == kill_at) throw Killed{};
      };
      bool killed = false;
      try {
        RunSweep(OtherGainSweep(), csv, after_interruption);
      } catch (const Killed&) {
        killed = true;
      }
      OutputFile::commit_hook = nullptr;
      if (!killed) break;  // past the last rename
      // Killed before its record was written, a fresh sweep leaves the other sweep's record,
      // and the resume is refused; the sweep is then run again.
      try {
        EXPECT_TRUE(RunSweep(OtherGainSweep(), csv, true).complete());
      } catch (const std::invalid_argument& e) {
        EXPECT_THAT(e.what(), HasSubstr("model.gx = 6.2 (this sweep: 7.0)"));
        EXPECT_FALSE(after_interruption);
        EXPECT_EQ(kill_at, 1);
        RunSweep(OtherGainSweep(), csv, false);
      }
      EXPECT_EQ(testing::Slurp(csv), reference);
    }
    EXPECT_EQ(kill_at, 5);  // the stamp, the sums, the journal, the CSV
  }
}

// Another sweep's CSV and checksums, copied beside this sweep's record, are not reused.
TEST(CsvJournalSinkTest, AnotherSweepsRowsAndSumsCopiedBesideTheRecordAreComputedAgain) {
  testing::TempDir dir;
  RunSweep(MixedSweep(), dir.file("a.csv"), false);
  RunSweep(OtherGainSweep(), dir.file("b.csv"), false);
  const std::string reference = testing::Slurp(dir.file("b.csv"));
  fs::copy_file(dir.file("a.csv"), dir.file("b.csv"), fs::copy_options::overwrite_existing);
  fs::copy_file(SumsPath(dir.file("a.csv")), SumsPath(dir.file("b.csv")),
                fs::copy_options::overwrite_existing);
  const SweepOutcome resumed = RunSweep(OtherGainSweep(), dir.file("b.csv"), true);
  EXPECT_EQ(resumed.reused, 0);
  EXPECT_EQ(resumed.computed, 4);
  EXPECT_EQ(testing::Slurp(dir.file("b.csv")), reference);
}

// A sweep into a complete CSV keeps it until the new result is complete: interrupted, the old
// CSV is still there, whole; the resume completes the new one.
TEST(CsvJournalSinkTest, AnInterruptedSweepLeavesTheCompleteCsvThere) {
  testing::TempDir dir;
  RunSweep(OtherGainSweep(), dir.file("reference.csv"), false);
  const std::string csv = dir.file("s.csv");
  RunSweep(MixedSweep(), csv, false);
  const std::string old = testing::Slurp(csv);
  int started = 0;
  const SweepOutcome part =
      RunSweep(OtherGainSweep(), csv, false, {}, [&] { return started++ >= 2; });
  ASSERT_TRUE(part.interrupted);
  EXPECT_EQ(testing::Slurp(csv), old);
  const SweepOutcome resumed = RunSweep(OtherGainSweep(), csv, true);
  EXPECT_EQ(resumed.reused, part.computed);
  EXPECT_EQ(testing::Slurp(csv), testing::Slurp(dir.file("reference.csv")));
  EXPECT_FALSE(fs::exists(JournalPath(csv)));
}

// Issue 28: a journal (and its record and sums) that went through an editor, with a UTF-8 BOM
// and CRLF line ends, was refused as "its header "...\r" is not this sweep's"; its rows are
// those of the plain text and are reused.
TEST(CsvJournalSinkTest, AJournalWithABomAndCrlfLineEndsIsResumed) {
  testing::TempDir dir;
  RunSweep(OtherGainSweep(), dir.file("reference.csv"), false);
  const std::string csv = dir.file("s.csv");
  int started = 0;
  const SweepOutcome part =
      RunSweep(OtherGainSweep(), csv, false, {}, [&] { return started++ >= 2; });
  ASSERT_TRUE(part.interrupted);
  ASSERT_GT(part.computed, 0);
  for (const std::string& path : {JournalPath(csv), SumsPath(csv), StampPath(csv)}) {
    std::string text = "\xef\xbb\xbf";
    for (const char c : testing::Slurp(path))
      text += c == '\n' ? std::string("\r\n") : std::string(1, c);
    std::ofstream(path, std::ios::binary) << text;
  }
  const SweepOutcome resumed = RunSweep(OtherGainSweep(), csv, true);
  EXPECT_EQ(resumed.reused, part.computed);
  EXPECT_EQ(testing::Slurp(csv), testing::Slurp(dir.file("reference.csv")));
}

TEST(CsvJournalSinkTest, RefusesRowsOfAnotherGrid) {
  testing::TempDir dir;
  const SweepSpec s = MixedSweep();
  const std::string text =
      "friction,rho_x,total_abs_error,stable,status,c_plus,critical_friction,converged\n"
      "3,0.5,1,true,completed,1,1,true\n";
  std::ofstream(dir.file("other.csv")) << text;
  try {
    RunSweep(s, dir.file("other.csv"), true);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not a point of this sweep"));
  }
  EXPECT_EQ(testing::Slurp(dir.file("other.csv")), text);
}

// A second journal on the same file is refused while the first is open, instead of both
// appending to it.
TEST(CsvJournalSinkTest, SecondSweepIntoTheSameFileIsRefused) {
  testing::TempDir dir;
  const SweepSpec s = MixedSweep();
  const SweepPlan plan = s.plan();
  const std::vector<const Metric*> metrics = SelectMetrics(s.metrics);
  const SweepLayout layout{plan, metrics};
  CsvJournalSink first(dir.file("s.csv"), false);
  first.Open(layout);
  for (bool resume : {false, true}) {
    CsvJournalSink second(dir.file("s.csv"), resume);
    try {
      second.Open(layout);
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("is being written by another sweep"));
    }
  }
  PointRow row;
  row.index = 1;
  row.cells = EvaluatePoint(plan.Params(1), metrics, s.transient);
  first.Add(row);
  first.Close(false);
  const std::string journal = testing::Slurp(JournalPath(dir.file("s.csv")));
  EXPECT_THAT(journal, HasSubstr("\n0.5,0.5,"));
  // Closed: the file is free for a resume, which keeps the row.
  CsvJournalSink third(dir.file("s.csv"), true);
  const std::vector<bool> done = third.Open(layout);
  EXPECT_EQ(done, (std::vector<bool>{false, true, false, false}));
}

TEST(OutputFileTest, TwoForOneTargetInOneProcessDoNotCollide) {
  testing::TempDir dir;
  const std::string target = dir.file("out.txt");
  {
    OutputFile a(target);
    OutputFile b(target);
    a.stream() << "from a\n";
    b.stream() << "from b\n";
    EXPECT_EQ(Names(dir.path()).size(), 2u);  // two temporaries, nothing else yet
    {
      OutputFile dropped(target);
      dropped.stream() << "never\n";
    }
    EXPECT_EQ(Names(dir.path()).size(), 2u);  // the dropped one removed only its own
    a.Commit();
    EXPECT_EQ(testing::Slurp(target), "from a\n");
    b.Commit();
    EXPECT_EQ(testing::Slurp(target), "from b\n");
  }
  EXPECT_EQ(Names(dir.path()), (std::vector<std::string>{"out.txt"}));
}

// The temporary's name cannot be guessed: a link planted under the old predictable name
// "<path>.tmp-<pid>" is neither followed nor touched.
TEST(OutputFileTest, DoesNotFollowALinkAtThePredictableName) {
  testing::TempDir dir;
  const std::string target = dir.file("out.txt");
  std::ofstream(dir.file("victim.txt")) << "keep me\n";
  const std::string planted = fmt::format("{}.tmp-{}", target, ::getpid());
  fs::create_symlink(dir.file("victim.txt"), planted);
  OutputFile f(target);
  f.stream() << "data\n";
  f.Commit();
  EXPECT_EQ(testing::Slurp(target), "data\n");
  EXPECT_EQ(testing::Slurp(dir.file("victim.txt")), "keep me\n");
  EXPECT_TRUE(fs::is_symlink(planted));
}

// A target that is a symbolic link is written through (the file it resolves to is replaced,
// the link stays); one to nothing is refused naming the field, the path and the link's text,
// and nothing is created.
TEST(OutputFileTest, WritesThroughALinkAndRefusesOneToNothing) {
  testing::TempDir dir;
  std::ofstream(dir.file("real.txt")) << "old\n";
  fs::create_symlink("real.txt", dir.file("link.txt"));
  {
    OutputFile f(dir.file("link.txt"));
    f.stream() << "new\n";
    f.Commit();
  }
  EXPECT_TRUE(fs::is_symlink(dir.file("link.txt")));
  EXPECT_EQ(testing::Slurp(dir.file("real.txt")), "new\n");
  EXPECT_EQ(OutputTarget(dir.file("link.txt"), "out"), fs::canonical(dir.file("real.txt")));
  EXPECT_EQ(OutputTarget(dir.file("new.txt"), "out"), dir.file("new.txt"));
  fs::create_symlink("nowhere/x.txt", dir.file("dangling.txt"));
  fs::create_symlink("loop_b", dir.file("loop_a"));
  fs::create_symlink("loop_a", dir.file("loop_b"));
  for (const char* name : {"dangling.txt", "loop_a"}) {
    const std::string path = dir.file(name);
    EXPECT_THAT([&] { OutputFile f(path, "table"); },
                ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(fmt::format(
                    "table = \"{}\" is invalid: it is a symbolic link to \"{}\", which leads to "
                    "no file",
                    path, fs::read_symlink(path).string()))));
  }
  EXPECT_EQ(Names(dir.path()),
            (std::vector<std::string>{"dangling.txt", "link.txt", "loop_a", "loop_b", "real.txt"}));
}

TEST(OutputFileTest, GetsTheUsualPermissionsAndNamesTheFieldOnFailure) {
  testing::TempDir dir;
  const mode_t mask = ::umask(022);
  ::umask(mask);
  OutputFile f(dir.file("p.txt"));
  f.stream() << std::string(200000, 'x');  // more than the buffer holds
  f.Commit();
  struct stat st {};
  ASSERT_EQ(::stat(dir.file("p.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  EXPECT_EQ(fs::file_size(dir.file("p.txt")), 200000u);
  try {
    OutputFile g(dir.file("missing/p.txt"), "figure");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("figure = \""));
    EXPECT_THAT(e.what(), HasSubstr("cannot be written"));
  }
}

}  // namespace
}  // namespace platoon
