#include "platoon/reproduction/reproduction.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/study/result_sink.h"

namespace platoon::reproduction {
namespace {

namespace fs = std::filesystem;

std::string Quoted(const std::string& s) { return fmt::format("\"{}\"", s); }

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The 64-bit FNV-1a hash of a file's bytes (RowChecksum of its whole text); empty when the
// file cannot be read (absent, a directory).
std::string FileChecksum(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "";
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) return "";
  return RowChecksum(text.str());
}

fs::path ManifestPath(const FigureDefinition& figure, const fs::path& dir) {
  return dir / (figure.name + ".manifest.json");
}

// The record of a finished figure: the parameters it was computed with and the size and
// checksum of every file it left.
nlohmann::ordered_json Manifest(const FigureDefinition& figure, const fs::path& dir) {
  nlohmann::ordered_json files = nlohmann::ordered_json::object();
  for (const std::string& file : figure.Outputs()) {
    std::error_code ec;
    const std::uintmax_t bytes = fs::file_size(dir / file, ec);
    files[file] = {{"bytes", ec ? 0 : bytes}, {"fnv1a", FileChecksum(dir / file)}};
  }
  return {{"params", figure.params}, {"files", files}};
}

// Why the figure in `dir` cannot be reused, or empty when it can: its manifest records this
// figure's parameters and every output is there with the recorded size and checksum, so the
// tables its checks read back are the ones it computed (not a file cut short, emptied or
// edited since).
std::string StaleReason(const FigureDefinition& figure, const fs::path& dir) {
  std::ifstream in(ManifestPath(figure, dir));
  if (!in) return kNoEarlierRun;
  nlohmann::ordered_json recorded;
  try {
    recorded = nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return "its record is unreadable";
  }
  if (!recorded.is_object() ||
      recorded.value("params", nlohmann::ordered_json()) != figure.params) {
    return "its parameters changed";
  }
  const nlohmann::ordered_json expected = Manifest(figure, dir);
  for (const auto& [file, entry] : expected["files"].items()) {
    if (entry["fnv1a"] == "") return file + " is missing";
    if (!recorded["files"].contains(file) || recorded["files"][file] != entry) {
      return file + " changed since it was written";
    }
  }
  return "";
}

// The first of `out` and its parents that is a symbolic link to nothing, with its target:
// create_directories would fail there with "File exists", which names neither.
std::optional<std::pair<fs::path, fs::path>> DanglingLink(const std::string& out) {
  std::error_code ec;
  fs::path prefix;
  for (const fs::path& part : fs::path(out)) {
    prefix /= part;
    if (!fs::is_symlink(fs::symlink_status(prefix, ec))) continue;
    if (fs::exists(fs::status(prefix, ec))) continue;
    return std::pair{prefix, fs::read_symlink(prefix, ec)};
  }
  return std::nullopt;
}

}  // namespace

void ReproductionOptions::Validate() const {
  if (threads < 0) ThrowInvalid("threads", static_cast<double>(threads), "must be >= 0");
  if (out.empty()) ThrowInvalid("out", Quoted(out), "must name a directory");
  if (const auto link = DanglingLink(out)) {
    ThrowInvalid("out", Quoted(out),
                 fmt::format("\"{}\" is a symbolic link to \"{}\", which does not exist; create "
                             "the target or write to another directory",
                             link->first.string(), link->second.string()));
  }
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    ThrowInvalid("out", Quoted(out), "names an existing file; must be a directory");
  }
}

void PrepareOutputDirectory(const std::string& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    ThrowInvalid("out", Quoted(out), fmt::format("cannot create the directory ({})", ec.message()));
  }
  if (!fs::is_directory(out)) ThrowInvalid("out", Quoted(out), "must be a directory");
  std::string probe = (fs::path(out) / ".platoon-write-test-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) {
    ThrowInvalid("out", Quoted(out),
                 fmt::format("the directory cannot be written ({})", std::strerror(errno)));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

std::vector<FigureDefinition> PaperFigures(const ReproductionOptions& options) {
  return PaperFigures(options.quick ? QuickSizes() : PaperSizes(), options.quick);
}

std::vector<FigureDefinition> ReproductionFigures(const ReproductionOptions& options) {
  std::vector<FigureDefinition> figures = PaperFigures(options);
  const Sizes sizes = options.quick ? QuickSizes() : PaperSizes();
  for (FigureDefinition& f : ExtensionFigures(sizes, options.quick)) {
    figures.push_back(std::move(f));
  }
  return figures;
}

ReproductionResult Reproduce(const ReproductionOptions& options,
                             const std::vector<FigureDefinition>& figures,
                             const ReproductionHooks& hooks) {
  options.Validate();
  if (!hooks.draw) throw std::logic_error("Reproduce needs a draw hook");
  const auto start = std::chrono::steady_clock::now();
  PrepareOutputDirectory(options.out);
  const fs::path dir(options.out);
  const auto stopped = [&] { return hooks.stop && hooks.stop(); };
  const FigureContext context{dir, !options.force, options.threads, hooks.stop};
  ReproductionResult result;
  const int count = static_cast<int>(figures.size());
  for (int i = 0; i < count; ++i) {
    const FigureDefinition& figure = figures[static_cast<std::size_t>(i)];
    if (stopped()) {
      result.interrupted = true;
      return result;
    }
    if (hooks.figure_started) hooks.figure_started(figure, i + 1, count);
    const auto figure_start = std::chrono::steady_clock::now();
    FigureRun run;
    run.name = figure.name;
    run.stale = options.force ? "--force" : StaleReason(figure, dir);
    run.reused = run.stale.empty();
    if (run.reused) {
      for (const std::string& file : figure.check_tables) {
        run.tables[file] = ReadCsvTable((dir / file).string());
      }
    } else {
      // Without its record a figure killed while it is computed is computed again.
      fs::remove(ManifestPath(figure, dir));
      run.tables = figure.compute(context);
      if (stopped()) {
        result.interrupted = true;
        return result;
      }
      for (const Plot& plot : figure.plots) hooks.draw(dir, plot);
      OutputFile params((dir / (figure.name + ".params.json")).string());
      params.stream() << figure.params.dump(2) << '\n';
      params.Commit();
      OutputFile manifest(ManifestPath(figure, dir).string());
      manifest.stream() << Manifest(figure, dir).dump(2) << '\n';
      manifest.Commit();
    }
    run.seconds = SecondsSince(figure_start);
    if (hooks.figure_finished) hooks.figure_finished(run);
    result.figures.push_back(std::move(run));
  }
  for (int i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    for (Check& c : figures[k].checks(result.figures[k].tables)) result.checks.push_back(c);
  }
  result.summary = Summarize(result.checks);
  result.total_seconds = SecondsSince(start);
  return result;
}

}  // namespace platoon::reproduction
