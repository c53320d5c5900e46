#include "brdf/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <utility>
#include <vector>

#include "brdf/error.h"

namespace brdf {
namespace {

std::mutex g_inputs_mutex;
std::set<std::pair<dev_t, ino_t>> g_inputs;

bool is_input(const struct stat& st) {
  std::lock_guard lock(g_inputs_mutex);
  return g_inputs.count({st.st_dev, st.st_ino}) > 0;
}

}  // namespace

void note_input(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  std::lock_guard lock(g_inputs_mutex);
  g_inputs.insert({st.st_dev, st.st_ino});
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

}  // namespace brdf
