#include "platoon/common/validation.h"

#include <unistd.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace platoon {

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{}", value);
}

std::string EscapeControl(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      out += fmt::format("\\x{:02x}", byte);
    }
  }
  return out;
}

void ThrowInvalid(std::string_view field, std::string_view value, std::string_view rule) {
  throw std::invalid_argument(fmt::format("{} = {} is invalid: {}", EscapeControl(field),
                                          EscapeControl(value), EscapeControl(rule)));
}

void ThrowInvalid(std::string_view field, double value, std::string_view rule) {
  ThrowInvalid(field, FormatNumber(value), rule);
}

double ParseNumber(std::string_view field, std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  const auto last = text.find_last_not_of(" \t");
  const std::string s = first == std::string_view::npos
                            ? std::string()
                            : std::string(text.substr(first, last - first + 1));
  char* end = nullptr;
  const double value = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) {
    ThrowInvalid(field, fmt::format("\"{}\"", text), "must be a number");
  }
  // strtod also reads C's hexadecimal floats (0x10 = 16): a typo more often than a wish.
  if (s.find_first_of("xX") != std::string::npos) {
    ThrowInvalid(field, fmt::format("\"{}\"", text), "must be a decimal number");
  }
  return value;
}

void RequireFinite(std::string_view field, double value) {
  if (!std::isfinite(value)) ThrowInvalid(field, value, "must be a finite number");
}

void RequirePositive(std::string_view field, double value) {
  RequireFinite(field, value);
  if (!(value > 0)) ThrowInvalid(field, value, "must be > 0");
}

void RequireInRange(std::string_view field, double value, double lo, double hi) {
  RequireFinite(field, value);
  if (value < lo || value > hi) {
    ThrowInvalid(field, value, fmt::format("must be in [{}, {}]", lo, hi));
  }
}

void RequireAtLeast(std::string_view field, std::int64_t value, std::int64_t min) {
  if (value < min) ThrowInvalid(field, fmt::format("{}", value), fmt::format("must be >= {}", min));
}

std::int64_t PhysicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || size <= 0) return 0;
  return static_cast<std::int64_t>(pages) * static_cast<std::int64_t>(size);
}

void RequireMemory(std::string_view field, std::string_view value, double bytes,
                   std::string_view what) {
  const double memory = static_cast<double>(PhysicalMemoryBytes());
  if (memory > 0 && !(bytes <= memory)) {
    ThrowInvalid(field, value,
                 fmt::format("{} needs about {:.3g} GB, more than this machine's {:.3g} GB of "
                             "memory",
                             what, bytes / 1e9, memory / 1e9));
  }
}

}  // namespace platoon
