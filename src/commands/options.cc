#include "platoon/commands/options.h"

namespace platoon::commands {

std::int64_t ParseInteger(std::string_view field, std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  const auto last = text.find_last_not_of(" \t");
  const std::string_view s =
      first == std::string_view::npos ? std::string_view() : text.substr(first, last - first + 1);
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) {
    ThrowInvalid(field, fmt::format("\"{}\"", text), "must be an integer");
  }
  return value;
}

bool ParseFlag(std::string_view field, std::string_view text) {
  if (text == "true") return true;
  if (text == "false") return false;
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be true or false");
}

}  // namespace platoon::commands
