#include "gantryd/formats/token_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "base/error.h"
#include "base/input_file.h"

namespace gantry::daemon {

namespace fs = std::filesystem;

std::string read_token_file(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw brdf::InputError("token file " + file.string() + ": cannot be read (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw brdf::InputError("token file " + file.string() + ": not a regular file");
  if (st.st_mode & 077)
    throw brdf::InputError("token file " + file.string() + ": readable or writable by others (mode " + [&] {
      char m[8];
      std::snprintf(m, sizeof m, "%04o", static_cast<unsigned>(st.st_mode & 07777));
      return std::string(m);
    }() + "); chmod 600 it");
  std::string t = brdf::read_file_unnoted(file, 8192, "token file");
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  if (t.size() < 16 || t.size() > 4096) throw brdf::InputError("token file " + file.string() + ": the token must have 16 to 4096 characters");
  for (const unsigned char c : t)
    if (c <= 0x20 || c >= 0x7f) throw brdf::InputError("token file " + file.string() + ": the token must be one line of visible ASCII characters");
  return t;
}

}  // namespace gantry::daemon
