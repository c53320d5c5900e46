#include "base/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "base/error.h"
#include "base/output_file.h"

namespace brdf {
namespace {

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  return "not a regular file";
}

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& what, const std::string& why) {
  throw InputError(path.string() + ": " + what + ": " + why);
}

void check_stat(const std::filesystem::path& path, const struct stat& st, std::uint64_t max_bytes, const std::string& what) {
  if (!S_ISREG(st.st_mode)) refuse(path, what, std::string(kind_of(st.st_mode)) + ", not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    refuse(path, what, std::to_string(st.st_size) + " bytes, above the limit of " + std::to_string(max_bytes));
}

// Opens without blocking (a FIFO swapped in after the check cannot stall the open) and checks again.
int open_checked(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what, struct stat* st) {
  if (::stat(path.c_str(), st) != 0) refuse(path, what, errno == ENOENT ? "no such file" : std::strerror(errno));
  check_stat(path, *st, max_bytes, what);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) refuse(path, what, std::string("cannot open: ") + std::strerror(errno));
  if (::fstat(fd, st) != 0 || !S_ISREG(st->st_mode) || static_cast<std::uint64_t>(st->st_size) > max_bytes) {
    ::close(fd);
    refuse(path, what, "changed while being opened");
  }
  return fd;
}

}  // namespace

std::uint64_t check_input_file(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) refuse(path, what, errno == ENOENT ? "no such file" : std::strerror(errno));
  check_stat(path, st, max_bytes, what);
  note_input(path);
  return static_cast<std::uint64_t>(st.st_size);
}

std::string read_input_file(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what) {
  std::string data = read_file_unnoted(path, max_bytes, what);
  note_input(path);
  return data;
}

std::string read_file_unnoted(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what) {
  struct stat st {};
  const int fd = open_checked(path, max_bytes, what, &st);
  std::string data(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::read(fd, data.data() + off, data.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      refuse(path, what, n == 0 ? "shorter than its size while being read" : std::string("read error: ") + std::strerror(e));
    }
    off += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return data;
}

std::string read_input_prefix(const std::filesystem::path& path, std::size_t bytes, const std::string& what, std::uint64_t max_bytes) {
  struct stat st {};
  const int fd = open_checked(path, max_bytes, what, &st);
  std::string data(std::min<std::size_t>(bytes, static_cast<std::size_t>(st.st_size)), '\0');
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::read(fd, data.data() + off, data.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    off += static_cast<std::size_t>(n);
  }
  ::close(fd);
  data.resize(off);
  return data;
}

nlohmann::json parse_json_input(const std::string& text, const std::string& where, int max_depth) {
  // JSON has no raw NUL (RFC 8259: control characters are escaped), and nlohmann's lexer would take one
  // as the end of the text and ignore what follows.
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(where + ": not valid JSON (a NUL byte at byte " + std::to_string(nul + 1) + ")");
  try {
    return nlohmann::json::parse(text, [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > max_depth) {
        throw InputError(where + ": nested deeper than " + std::to_string(max_depth) + " levels");
      }
      return true;
    });
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(where + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::out_of_range& e) {
    // 406: a number beyond double (1e400); the message names the text.
    std::string m = e.what();
    const auto p = m.find("number overflow");
    throw InputError(where + ": " + (p == std::string::npos ? std::string("a value out of range") : m.substr(p)));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON");
  }
}

nlohmann::json read_json_input(const std::filesystem::path& path, const std::string& what, std::uint64_t max_bytes, int max_depth) {
  return parse_json_input(read_input_file(path, max_bytes, what), path.string(), max_depth);
}

nlohmann::json read_json_for_display(const std::filesystem::path& path, const std::string& what) {
  return parse_json_input(read_file_unnoted(path, kMaxJsonBytes, what), path.string(), kMaxJsonDepth);
}

std::string json_excerpt(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 60) {
    s.resize(57);
    s += "...";
  }
  return s;
}

}  // namespace brdf
