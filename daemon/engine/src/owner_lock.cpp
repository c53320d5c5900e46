#include "gantryd/engine/owner_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "base/error.h"

namespace gantry::daemon {

OwnerLock::OwnerLock(const std::filesystem::path& file, const std::string& what, const std::string& holder) {
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) throw std::runtime_error(file.string() + ": cannot open the lock of " + what + " (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[512] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string other = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("holder unknown");
    while (!other.empty() && (other.back() == '\n' || other.back() == '\0')) other.pop_back();
    ::close(fd_);
    fd_ = -1;
    throw brdf::InputError(what + " is in use by another gantryd (" + other + "); lock " + file.string());
  }
  // Should the write fail, only the holder's description is lost: the lock holds all the same.
  const std::string text = holder + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, text.data(), text.size(), 0);
}

OwnerLock::~OwnerLock() {
  if (fd_ >= 0) ::close(fd_);
}

std::string lock_file_name(const std::string& prefix, const std::string& name) {
  std::string out = prefix;
  for (const unsigned char c : name.substr(0, 128)) out += std::isalnum(c) || c == '.' || c == '_' || c == '-' ? static_cast<char>(c) : '_';
  return out + ".lock";
}

}  // namespace gantry::daemon
