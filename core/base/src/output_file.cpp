#include "base/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "base/error.h"

namespace brdf {
namespace {

std::mutex g_inputs_mutex;
// Each input by (device, inode), with the path it was read from: it stays an input only while that
// path still names that inode. An input since removed or replaced is gone, and the inode the file
// system may give to a later file (a long-running service writes many) is no input.
std::map<std::pair<dev_t, ino_t>, std::set<std::string>> g_inputs;

bool is_input(const struct stat& st) {
  std::lock_guard lock(g_inputs_mutex);
  const auto it = g_inputs.find({st.st_dev, st.st_ino});
  if (it == g_inputs.end()) return false;
  std::erase_if(it->second, [&](const std::string& p) {
    struct stat now {};
    return ::stat(p.c_str(), &now) != 0 || now.st_dev != st.st_dev || now.st_ino != st.st_ino;
  });
  if (!it->second.empty()) return true;
  g_inputs.erase(it);
  return false;
}

}  // namespace

void note_input(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec);
  std::lock_guard lock(g_inputs_mutex);
  g_inputs[{st.st_dev, st.st_ino}].insert((ec ? path : abs).string());
}

bool path_within(const std::filesystem::path& p, const std::filesystem::path& dir) {
  std::error_code ec;
  const auto rel = std::filesystem::weakly_canonical(std::filesystem::absolute(p, ec), ec)
                       .lexically_relative(std::filesystem::weakly_canonical(std::filesystem::absolute(dir, ec), ec));
  return !rel.empty() && *rel.begin() != "..";
}

void check_output_folder(const std::filesystem::path& dir, const std::string& what) {
  std::lock_guard lock(g_inputs_mutex);
  for (const auto& [key, paths] : g_inputs)
    for (const std::string& p : paths) {
      struct stat now {};
      if (::stat(p.c_str(), &now) != 0 || now.st_dev != key.first || now.st_ino != key.second) continue;  // gone
      if (path_within(p, dir) && !path_within(dir, p))  // inside it, not the folder itself
        throw InputError(dir.string() + ": " + what + ": holds " + p + ", an input of this command; choose another folder");
    }
}

void check_output_target(const std::filesystem::path& target, const std::string& what) {
  struct stat st {};
  // A symbolic link is never replaced (the rename would put the file where the link was, not where
  // it points): the message names what it points to.
  if (::lstat(target.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    std::error_code ec;
    const std::filesystem::path to = std::filesystem::read_symlink(target, ec);
    const bool dangling = ::stat(target.c_str(), &st) != 0;
    throw InputError(target.string() + ": " + what + ": a symbolic link to " + (ec ? std::string("?") : to.string()) +
                     (dangling ? std::string(" (") + std::strerror(errno) + ")" : std::string()) +
                     "; refusing to replace it (name the file itself)");
  }
  if (::stat(target.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw InputError(target.string() + ": " + what + ": the target exists and is not a regular file; refusing to replace it");
    if (is_input(st)) throw InputError(target.string() + ": " + what + ": the same file as an input of this command; choose another output");
  } else if (errno != ENOENT) {
    throw InputError(target.string() + ": " + what + ": " + std::strerror(errno));
  } else {
    // Absent: its folder must take it, checked now rather than after the work.
    const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    if (::stat(dir.c_str(), &st) != 0)
      throw InputError(target.string() + ": " + what + ": the folder " + dir.string() + ": " + std::strerror(errno));
    if (!S_ISDIR(st.st_mode)) throw InputError(target.string() + ": " + what + ": " + dir.string() + " is not a folder");
    if (::access(dir.c_str(), W_OK) != 0)
      throw InputError(target.string() + ": " + what + ": the folder " + dir.string() + " does not take files: " + std::strerror(errno));
  }
}

bool is_temporary_output(const std::string& n) {
  static constexpr std::string_view kMark = ".tmp.";
  return n.size() > 1 + kMark.size() + 6 && n[0] == '.' && n.compare(n.size() - 6 - kMark.size(), kMark.size(), kMark) == 0;
}

int remove_temporary_outputs(const std::filesystem::path& dir) {
  int removed = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (is_temporary_output(e.path().filename().string()) && std::filesystem::is_regular_file(e.symlink_status()))
      removed += std::filesystem::remove(e.path(), ec) ? 1 : 0;
  return removed;
}

OutputFile::OutputFile(const std::filesystem::path& target, const std::string& what) : target_(target), what_(what) {
  check_output_target(target, what);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string name = ".";
  name += target.filename().string();
  name += ".tmp.XXXXXX";
  const std::string t = (dir / name).string();
  std::vector<char> buf(t.begin(), t.end());
  buf.push_back('\0');
  fd_ = ::mkstemp(buf.data());
  if (fd_ < 0) {
    const int e = errno;
    const std::string msg = target.string() + ": " + what + ": cannot create a file in " + dir.string() + ": " + std::strerror(e);
    // A folder that is missing, read-only or not a folder is the caller's path; a full disk is not.
    if (e == EACCES || e == EROFS || e == ENOENT || e == ENOTDIR || e == ENAMETOOLONG || e == ELOOP || e == EPERM)
      throw InputError(msg);
    throw std::runtime_error(msg);
  }
  temp_ = buf.data();
  ::fchmod(fd_, 0644);
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void OutputFile::fail(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  temp_.clear();
  throw std::runtime_error(target_.string() + ": " + what_ + ": " + why + " (nothing written; an earlier file is kept)");
}

void OutputFile::write(const void* data, std::size_t bytes) {
  if (fd_ < 0) fail("already closed");
  const auto* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(std::string("write failed: ") + (n == 0 ? "no progress" : std::strerror(errno)));
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
}

void OutputFile::commit() {
  if (fd_ < 0) fail("already closed");
  if (::fsync(fd_) != 0) fail(std::string("fsync failed: ") + std::strerror(errno));
  const int fd = std::exchange(fd_, -1);
  if (::close(fd) != 0) fail(std::string("close failed: ") + std::strerror(errno));
  // The target is checked again: something may have appeared there since.
  struct stat st {};
  if (::lstat(target_.c_str(), &st) == 0 && (!S_ISREG(st.st_mode) || is_input(st))) fail("the target is no longer a replaceable file");
  if (::rename(temp_.c_str(), target_.c_str()) != 0) fail(std::string("rename failed: ") + std::strerror(errno));
  committed_ = true;
  const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_output_file(const std::filesystem::path& target, std::string_view bytes, const std::string& what) {
  OutputFile f(target, what);
  f.write(bytes);
  f.commit();
}

OutputSet::~OutputSet() {
  for (const Entry& e : entries_) ::unlink(e.temp.c_str());
}

std::filesystem::path OutputSet::add(const std::filesystem::path& target, const std::string& what) {
  check_output_target(target, what);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string name = ".";  // built by appending: GCC 12 warns (-Wrestrict) on "." + string + "..."
  name += target.filename().string();
  name += ".tmp.XXXXXX";
  std::string t = (dir / name).string();
  const int fd = ::mkstemp(t.data());
  if (fd < 0) throw std::runtime_error(target.string() + ": " + what + ": cannot create a file in " + dir.string() + ": " + std::strerror(errno));
  ::close(fd);
  entries_.push_back({t, target, what});
  return t;
}

void OutputSet::commit() {
  for (const Entry& e : entries_) check_output_target(e.target, e.what);
  for (const Entry& e : entries_)
    if (::rename(e.temp.c_str(), e.target.c_str()) != 0)
      throw std::runtime_error(e.target.string() + ": " + e.what + ": cannot be replaced: " + std::strerror(errno));
  entries_.clear();
}

}  // namespace brdf
