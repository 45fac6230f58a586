#pragma once
// The plain read of an input file named by a field (`--vehicle-params`), for the readers of
// file formats: the whole file as bytes, or the project's error message.

#include <optional>
#include <string>
#include <string_view>

namespace platoon {

// The file's contents. One that does not exist, is not a regular file (a directory, a FIFO,
// a device) or cannot be read throws std::invalid_argument
// "<field> = "<path>" is invalid: <reason>".
// The file is recorded as an input of this run (RecordInput).
std::string ReadRegularFile(std::string_view field, const std::string& path);

// The text of an input written by another tool, as the readers of the text formats (the TOML
// scenario, the vehicle CSV, the sweep journal) take it: without a leading UTF-8 byte-order
// mark, and with every CRLF line end made LF. Editors on Windows write both; read as they are,
// the mark becomes part of the first key or cell and the CR part of the last one.
std::string PlainText(std::string_view text);

// The inputs of a run, by device and inode, so that no output is written over one, under any
// name (a symbolic or hard link included): OutputFile refuses a target that is a recorded input.
// Thread-safe. A process runs one command (the CLI); the Python module forgets the inputs when
// a call starts while no other call runs.
void RecordInput(std::string_view field, const std::string& path);
// `<field> = "<path>"` of the recorded input that is the same file as `path`, if any.
std::optional<std::string> RecordedInputAt(const std::string& path);
void ForgetInputs();

}  // namespace platoon
