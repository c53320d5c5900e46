#pragma once
// Files checked once and trusted while unchanged. A stamp per file, in a folder of the caller's, holds
// what fstat() said of the file when it was checked (device, inode, size, modification and
// status-change times to the nanosecond: git's index trusts the same to skip re-reading a file) and
// the caller's fingerprint of its content (a model: the checksum its header declares). A process can
// set a file's modification time back, not its status-change time, so any write since makes the
// file unverified; so does a missing, unreadable or different stamp. A stamp that cannot be written
// is left out (the file is checked again next time).
#include <sys/stat.h>

#include <filesystem>
#include <string>

namespace brdf {

class VerifiedFiles {
 public:
  explicit VerifiedFiles(std::filesystem::path folder) : folder_(std::move(folder)) {}
  // `st`: fstat() of the descriptor the caller read the file through.
  bool verified(const std::filesystem::path& file, const struct stat& st, const std::string& fingerprint) const;
  void record(const std::filesystem::path& file, const struct stat& st, const std::string& fingerprint) const;
  const std::filesystem::path& folder() const { return folder_; }

 private:
  std::filesystem::path stamp_of(const std::filesystem::path& file) const;
  std::filesystem::path folder_;
};

}  // namespace brdf
