#include "brdf/output_file.h"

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

#include "brdf/error.h"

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

void check_output_folder(const std::filesystem::path& dir, const std::string& what) {
  std::error_code ec;
  const std::filesystem::path d = std::filesystem::weakly_canonical(std::filesystem::absolute(dir, ec), ec);
  std::lock_guard lock(g_inputs_mutex);
  for (const auto& [key, paths] : g_inputs)
    for (const std::string& p : paths) {
      struct stat now {};
      if (::stat(p.c_str(), &now) != 0 || now.st_dev != key.first || now.st_ino != key.second) continue;  // gone
      const std::filesystem::path f = std::filesystem::weakly_canonical(p, ec);
      const auto rel = f.lexically_relative(d);
      if (!rel.empty() && *rel.begin() != ".." && rel != ".")
        throw InputError(dir.string() + ": " + what + ": holds " + p + ", an input of this command; choose another folder");
    }
}

void check_output_target(const std::filesystem::path& target, const std::string& what) {
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw InputError(target.string() + ": " + what + ": the target exists and is not a regular file; refusing to replace it");
    if (is_input(st)) throw InputError(target.string() + ": " + what + ": the same file as an input of this command; choose another output");
  } else if (errno != ENOENT) {
    throw InputError(target.string() + ": " + what + ": " + std::strerror(errno));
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
  if (fd_ < 0) throw std::runtime_error(target.string() + ": " + what + ": cannot create a file in " + dir.string() + ": " + std::strerror(errno));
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
  if (::stat(target_.c_str(), &st) == 0 && (!S_ISREG(st.st_mode) || is_input(st))) fail("the target is no longer a replaceable file");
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
