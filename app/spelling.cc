#include "spelling.h"

#include <algorithm>
#include <string_view>

namespace platoon::cli {
namespace {

// The optimal string alignment distance: insertions, deletions, substitutions and
// transpositions of neighbours, each 1.
std::size_t OsaDistance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace

std::vector<std::string> HyphenatedArguments(int argc, const char* const* argv) {
  std::vector<std::string> out(argv, argv + argc);
  for (std::size_t i = 1; i < out.size(); ++i) {
    std::string& arg = out[i];
    if (arg == "--") break;
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) continue;
    const std::size_t end = std::min(arg.find('='), arg.size());
    std::replace(arg.begin() + 2, arg.begin() + static_cast<std::ptrdiff_t>(end), '_', '-');
  }
  return out;
}

std::optional<std::string> NearestOption(const CLI::App& command, const std::string& option) {
  const std::string_view name =
      std::string_view(option).substr(option.compare(0, 2, "--") == 0 ? 2 : 0);
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  // The nearest by edit distance within the limit; failing that, the one name that extends
  // this one or that this one extends (at least 4 letters in common).
  std::vector<std::string> nearest, prefixed;
  std::size_t best = limit + 1;
  for (const CLI::Option* opt : command.get_options()) {
    for (const std::string& candidate : opt->get_lnames()) {
      const std::size_t distance = OsaDistance(name, candidate);
      if (distance < best) {
        best = distance;
        nearest.clear();
      }
      if (distance == best) nearest.push_back(candidate);
      if (std::min(candidate.size(), name.size()) >= 4 &&
          (candidate.rfind(name, 0) == 0 || name.rfind(candidate, 0) == 0)) {
        prefixed.push_back(candidate);
      }
    }
  }
  if (best <= limit) {
    if (nearest.size() == 1) return "--" + nearest.front();
    return std::nullopt;
  }
  if (prefixed.size() == 1) return "--" + prefixed.front();
  return std::nullopt;
}

}  // namespace platoon::cli
