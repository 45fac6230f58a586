#pragma once
// The version of platoon: CMake's project version (project(platoon VERSION ...)), the one
// place it is set; `platoon --version` and `platoon.__version__` print it.

#include <string_view>

namespace platoon {

// "MAJOR.MINOR.PATCH".
std::string_view Version();

}  // namespace platoon
