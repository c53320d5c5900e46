#include "base/verified_files.h"

#include <fstream>
#include <iterator>
#include <system_error>

#include "base/checksum.h"
#include "base/output_file.h"

namespace brdf {
namespace {

constexpr std::size_t kMaxStampBytes = 8192;

std::string stamp_text(const std::filesystem::path& file, const struct stat& st, const std::string& fingerprint) {
  return "gantry-verified 1\n" + file.string() + "\n" + std::to_string(st.st_dev) + " " + std::to_string(st.st_ino) + " " +
         std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec) + " " +
         std::to_string(st.st_ctim.tv_sec) + "." + std::to_string(st.st_ctim.tv_nsec) + "\n" + fingerprint + "\n";
}

}  // namespace

std::filesystem::path VerifiedFiles::stamp_of(const std::filesystem::path& file) const {
  const std::string name = file.string();
  return folder_ / (hex64(xxh3_64(name.data(), name.size())) + ".stamp");
}

bool VerifiedFiles::verified(const std::filesystem::path& file, const struct stat& st, const std::string& fingerprint) const {
  const std::filesystem::path absolute = std::filesystem::absolute(file);
  std::ifstream in(stamp_of(absolute), std::ios::binary);
  if (!in) return false;
  std::string text;
  text.resize(kMaxStampBytes + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text == stamp_text(absolute, st, fingerprint);
}

void VerifiedFiles::record(const std::filesystem::path& file, const struct stat& st, const std::string& fingerprint) const {
  const std::filesystem::path absolute = std::filesystem::absolute(file);
  try {
    std::error_code ec;
    std::filesystem::create_directories(folder_, ec);
    write_output_file(stamp_of(absolute), stamp_text(absolute, st, fingerprint), "verification stamp");
  } catch (const std::exception&) {
    // Not kept: the file is checked again next time.
  }
}

}  // namespace brdf
