#pragma once
// The API's bearer token file, read the same way by the service and by its client (gantryctl).
#include <filesystem>
#include <string>

namespace gantry::daemon {

// A token file: a regular file, not readable or writable by group or others, 16 to 4096 visible
// characters (one line; one trailing newline allowed). InputError naming the file and the problem.
std::string read_token_file(const std::filesystem::path& file);

}  // namespace gantry::daemon
