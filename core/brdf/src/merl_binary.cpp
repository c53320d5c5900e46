#include "brdf/merl_binary.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"

static_assert(std::endian::native == std::endian::little, "MERL files are little-endian");

namespace brdf {
namespace {

constexpr std::size_t kHeaderBytes = 3 * sizeof(std::int32_t);
constexpr std::size_t kPayloadBytes = 3 * merl::kCells * sizeof(double);
constexpr std::size_t kFileBytes = kHeaderBytes + kPayloadBytes;

std::string channel_name(std::size_t c) { return c == 0 ? "red" : c == 1 ? "green" : "blue"; }

void check_header(const std::string& data, const std::string& where) {
  const std::size_t size = data.size();
  if (size < kHeaderBytes) throw InputError(where + ": truncated MERL file: " + std::to_string(size) +
                                            " bytes, the header alone is 12");
  std::int32_t dims[3];
  std::memcpy(dims, data.data(), sizeof dims);
  if (dims[0] != merl::kThetaHBins || dims[1] != merl::kThetaDBins || dims[2] != merl::kPhiDBins)
    throw InputError(where + ": MERL header dimensions are " + std::to_string(dims[0]) + " x " +
                     std::to_string(dims[1]) + " x " + std::to_string(dims[2]) + ", expected 90 x 90 x 180");
}

void check_size(std::size_t size, const std::string& where) {
  if (size < kFileBytes)
    throw InputError(where + ": truncated MERL file: " + std::to_string(size) + " bytes, expected " + std::to_string(kFileBytes));
  if (size > kFileBytes)
    throw InputError(where + ": oversized MERL file: " + std::to_string(size) + " bytes, expected " + std::to_string(kFileBytes));
}

}  // namespace

void check_merl_binary(const std::filesystem::path& path) {
  const std::uint64_t size = check_input_file(path, 2 * kFileBytes, "MERL .binary file");
  if (size < kHeaderBytes) check_size(size, path.string());
  std::string head = read_input_prefix(path, kHeaderBytes, "MERL .binary file");
  check_header(head, path.string());
  check_size(size, path.string());
}

MerlTable read_merl_binary(const std::filesystem::path& path) {
  // Up to twice the size is read so that an oversized file is named as such.
  return parse_merl_binary(read_input_file(path, 2 * kFileBytes, "MERL .binary file"), path.string());
}

MerlTable parse_merl_binary(const std::string& data, const std::string& where) {
  check_header(data, where);
  check_size(data.size(), where);
  MerlTable t;
  std::memcpy(t.raw.data(), data.data() + kHeaderBytes, kPayloadBytes);
  for (std::size_t n = 0; n < t.raw.size(); ++n) {
    if (!std::isfinite(t.raw[n])) {
      const std::size_t c = n / merl::kCells, l = n % merl::kCells;
      const merl::Cell cell = merl::cell_of(l);
      throw InputError(where + ": non-finite value in " + channel_name(c) + " channel at cell [" +
                       std::to_string(cell.theta_h) + ", " + std::to_string(cell.theta_d) + ", " +
                       std::to_string(cell.phi_d) + "] (linear " + std::to_string(l) + ")");
    }
  }
  return t;
}

void write_merl_binary(const std::filesystem::path& path, const MerlTable& table) {
  if (table.raw.size() != 3 * merl::kCells)
    throw InputError(path.string() + ": MERL table has " + std::to_string(table.raw.size()) +
                     " values, expected " + std::to_string(3 * merl::kCells));
  for (std::size_t n = 0; n < table.raw.size(); ++n)
    if (!std::isfinite(table.raw[n]))
      throw InputError(path.string() + ": refusing to write a non-finite value at index " + std::to_string(n));
  OutputFile out(path, "MERL .binary file");
  const std::int32_t dims[3] = {merl::kThetaHBins, merl::kThetaDBins, merl::kPhiDBins};
  out.write(dims, sizeof dims);
  out.write(table.raw.data(), kPayloadBytes);
  out.commit();
}

}  // namespace brdf
