#pragma once
// An exclusive advisory lock (flock) on a file, held for the object's life and released by the
// kernel when the process ends however it ends, so a lock is never stale. The file records who holds
// it, so that the refusal can name the holder. One daemon per data folder and one per gantry
// (docs/operations.md).
#include <filesystem>
#include <string>

namespace gantry::daemon {

class OwnerLock {
 public:
  // Takes the lock on `file` (created 0644 if missing, never followed through a symlink) and writes
  // `holder` into it. InputError "WHAT is in use by another gantryd (HOLDER); lock FILE" when another
  // process holds it; runtime_error when the file cannot be opened.
  OwnerLock(const std::filesystem::path& file, const std::string& what, const std::string& holder);
  ~OwnerLock();
  OwnerLock(const OwnerLock&) = delete;
  OwnerLock& operator=(const OwnerLock&) = delete;

 private:
  int fd_ = -1;
};

// A file name for a lock of `name`: letters, digits, '.', '_' and '-' kept, anything else as '_'.
std::string lock_file_name(const std::string& prefix, const std::string& name);

}  // namespace gantry::daemon
