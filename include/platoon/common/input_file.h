#pragma once
// The plain read of an input file named by a field (`--vehicle-params`), for the readers of
// file formats: the whole file as bytes, or the project's error message.

#include <string>
#include <string_view>

namespace platoon {

// The file's contents. One that does not exist, is not a regular file (a directory, a FIFO,
// a device) or cannot be read throws std::invalid_argument
// "<field> = "<path>" is invalid: <reason>".
std::string ReadRegularFile(std::string_view field, const std::string& path);

}  // namespace platoon
