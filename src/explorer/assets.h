#pragma once
// The files of the page (web/), embedded at build time by cmake/EmbedFiles.cmake.

#include <string_view>
#include <vector>

namespace platoon::explorer {

struct Asset {
  std::string_view path;  // the URL path: "/index.html", "/uPlot.iife.min.js"
  std::string_view mime;
  std::string_view data;
};

const std::vector<Asset>& Assets();

}  // namespace platoon::explorer
