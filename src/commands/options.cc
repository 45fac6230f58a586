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

void RequirePaperMember(const PlatoonParams& params, std::string_view command) {
  if (params.paper_member()) return;
  const std::string rule = fmt::format(
      "`platoon {}` covers the paper's member of the model family (plant paper, headway 0, "
      "look-ahead 1 with weight 1, no feedforward); simulate, frequency, stability and sweep take "
      "every member, and transient every member without a headway",
      command);
  if (params.plant != Plant::kPaper) {
    ThrowInvalid("plant", fmt::format("\"{}\"", PlantName(params.plant)), rule);
  }
  if (params.headway != 0) ThrowInvalid("headway", params.headway, rule);
  if (params.feedforward) ThrowInvalid("feedforward", "true", rule);
  if (const PlatoonParams::DelayRef d = params.first_delay(); !d.field.empty()) {
    ThrowInvalid(d.field, d.value,
                 fmt::format("`platoon {}` covers the paper's member of the model family, without "
                             "delays",
                             command));
  }
  if (params.look_ahead != 1) ThrowInvalid("look_ahead", fmt::format("{}", params.look_ahead), rule);
  ThrowInvalid("look_ahead_weights", fmt::format("{}", fmt::join(params.look_ahead_weights, ",")),
               rule);
}

}  // namespace platoon::commands
