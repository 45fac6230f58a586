#include "platoon/reproduction/reproduction.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"

namespace platoon::reproduction {
namespace {

namespace fs = std::filesystem;

std::string Quoted(const std::string& s) { return fmt::format("\"{}\"", s); }

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The parameters a cached figure was computed with; null when absent or unreadable.
nlohmann::ordered_json ReadStamp(const fs::path& stamp) {
  std::ifstream in(stamp);
  if (!in) return nullptr;
  try {
    return nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

bool Reusable(const FigureDefinition& figure, const fs::path& dir) {
  if (ReadStamp(dir / (figure.name + ".params.json")) != figure.params) return false;
  for (const std::string& file : figure.Outputs()) {
    if (!fs::exists(dir / file)) return false;
  }
  return true;
}

}  // namespace

void ReproductionOptions::Validate() const {
  if (threads < 0) ThrowInvalid("threads", static_cast<double>(threads), "must be >= 0");
  if (out.empty()) ThrowInvalid("out", Quoted(out), "must name a directory");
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
    run.reused = !options.force && Reusable(figure, dir);
    const fs::path stamp = dir / (figure.name + ".params.json");
    if (run.reused) {
      for (const std::string& file : figure.check_tables) {
        run.tables[file] = ReadCsvTable((dir / file).string());
      }
    } else {
      fs::remove(stamp);
      run.tables = figure.compute(context);
      if (stopped()) {
        result.interrupted = true;
        return result;
      }
      for (const Plot& plot : figure.plots) hooks.draw(dir, plot);
      OutputFile file(stamp.string());
      file.stream() << figure.params.dump(2) << '\n';
      file.Commit();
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
