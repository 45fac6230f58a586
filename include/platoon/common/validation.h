#pragma once
// One place that turns a rejected input into the project's error message:
// "<field> = <value> is invalid: <rule>".

#include <cstdint>
#include <string>
#include <string_view>

namespace platoon {

// Shortest text that parses back to the same double ("0.1", "nan", "inf").
std::string FormatNumber(double value);

// Throws std::invalid_argument("<field> = <value> is invalid: <rule>").
[[noreturn]] void ThrowInvalid(std::string_view field, std::string_view value,
                               std::string_view rule);
[[noreturn]] void ThrowInvalid(std::string_view field, double value, std::string_view rule);

// Parses a whole string as a number ("nan" and "inf" included; validation comes after);
// anything else throws "<field> = "<text>" is invalid: must be a number".
double ParseNumber(std::string_view field, std::string_view text);

// Each Require* throws through ThrowInvalid when its rule does not hold.
void RequireFinite(std::string_view field, double value);
void RequirePositive(std::string_view field, double value);                       // finite and > 0
void RequireInRange(std::string_view field, double value, double lo, double hi);  // [lo, hi]
void RequireAtLeast(std::string_view field, std::int64_t value, std::int64_t min);

// The machine's physical memory [bytes] (sysconf), or 0 where it cannot be read.
std::int64_t PhysicalMemoryBytes();
// Refuses an input whose estimated memory `bytes` (`what` says of what) exceeds the physical
// memory, before anything is allocated: "<field> = <value> is invalid: <what> needs about
// <bytes> GB, more than this machine's <memory> GB". A `bytes` < 0 stands for an estimate that
// overflowed.
void RequireMemory(std::string_view field, std::string_view value, double bytes,
                   std::string_view what);

}  // namespace platoon
