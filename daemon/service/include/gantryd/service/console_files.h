#pragma once
// The web console's static files (daemon/service/console/), built into gantryd by console/embed.cmake
// and served from memory at / and /console/NAME (http_api.cpp). They hold no data: every figure the
// pages show comes from the API, with the API's token rules.
#include <cstddef>
#include <string_view>
#include <vector>

namespace gantry::daemon {

struct ConsoleFile {
  std::string_view name;  // as under console/, e.g. "console.js"
  const unsigned char* data;
  std::size_t size;       // bytes
};

const std::vector<ConsoleFile>& console_files();

}  // namespace gantry::daemon
