#pragma once
// One place that turns a rejected input into the project's error message:
// "<field> = <value> is invalid: <rule>".

#include <cstdint>
#include <string>
#include <string_view>

namespace platoon {

// Shortest text that parses back to the same double ("0.1", "nan", "inf").
std::string FormatNumber(double value);

// `text` with every control character (bytes 0x00-0x1f and 0x7f) written as an escape: \n, \r,
// \t, else \xNN (a NUL as \x00). Every message that quotes user text goes through it, so that a
// NUL cannot cut the message off (what() is a C string) and a CR or a newline cannot make it
// show something else. Other bytes, UTF-8 included, are kept.
std::string EscapeControl(std::string_view text);

// Throws std::invalid_argument("<field> = <value> is invalid: <rule>"), each part through
// EscapeControl.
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
