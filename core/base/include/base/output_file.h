#pragma once
// The one output layer for every file the tools write (docs/reliability.md): the bytes go to a
// temporary file beside the target; every write is checked (a full disk is an error, never a short
// file), the file is flushed, fsynced and closed, and only then renamed over the target, which must be
// a regular file or absent (a device, a directory, a FIFO or a symbolic link at the target is refused,
// /dev/null included). A target that is the same file as anything this process has read (an input) is refused.
// On any failure the earlier file stays as it was and the temporary is removed.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace brdf {

class OutputFile {
 public:
  // Checks the target and creates the temporary; InputError for a refused target (a symbolic link, a
  // device, an input) or a folder that is missing, read-only or not a folder; runtime_error for a
  // folder that cannot take the file otherwise (no space, no inodes).
  OutputFile(const std::filesystem::path& target, const std::string& what);
  ~OutputFile();  // removes the temporary unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const void* data, std::size_t bytes);  // runtime_error naming the target on a failed write
  void write(std::string_view s) { write(s.data(), s.size()); }
  // fsync, close, rename over the target, fsync the folder.
  void commit();

 private:
  [[noreturn]] void fail(const std::string& why);
  std::filesystem::path target_, temp_;
  std::string what_;
  int fd_ = -1;
  bool committed_ = false;
};

// The files of one command, written as a set: add() checks a target and names the temporary file to
// write it to (beside it, named as OutputFile's temporaries); commit() renames every one into place,
// so that nothing of the earlier set changes before the whole new set is written. Destroyed without
// commit(), it removes the temporaries and every target stays as it was.
class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  std::filesystem::path add(const std::filesystem::path& target, const std::string& what = "output");
  void commit();  // InputError or runtime_error naming the target that could not be replaced

 private:
  struct Entry {
    std::filesystem::path temp, target;
    std::string what;
  };
  std::vector<Entry> entries_;
};

// The checks OutputFile makes of its target, for a command to make before long work (after it has
// opened its inputs): InputError when the target would be refused.
void check_output_target(const std::filesystem::path& target, const std::string& what);

// The whole file at once.
void write_output_file(const std::filesystem::path& target, std::string_view bytes, const std::string& what);

// The temporary files OutputFile leaves when its process is killed mid-write (".NAME.tmp.XXXXXX"):
// whether a name is one, and removing those directly in `dir` (the number removed). Never results.
bool is_temporary_output(const std::string& file_name);
int remove_temporary_outputs(const std::filesystem::path& dir);

// Whether `p` is `dir` or lies inside it, both resolved through existing symbolic links and `..`
// (weakly_canonical: neither need exist).
bool path_within(const std::filesystem::path& p, const std::filesystem::path& dir);

// InputError when `dir` (or a folder inside it) holds a file this process read: an output folder
// never holds an input.
void check_output_folder(const std::filesystem::path& dir, const std::string& what);

// Remembers a file this process read, so that no output replaces it (called by the input layer and
// by the model loader). `path` must exist.
void note_input(const std::filesystem::path& path);

}  // namespace brdf
