#pragma once
// Base64 (RFC 4648, standard alphabet, '=' padding) for embedding figures in the HTML report.
// Debian has no small C++ library for it that the project already uses; this is the whole of it.

#include <string>
#include <string_view>

namespace platoon {

std::string Base64Encode(std::string_view data);

}  // namespace platoon
