#include "brdf/model_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>

#include <nlohmann/json.hpp>

#include "base/checksum.h"
#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "base/units.h"
#include "base/verified_files.h"
#include "brdf/dirs_file.h"
#include "brdf/merl_grid.h"

namespace brdf {
namespace {

using Json = nlohmann::json;

enum SectionId { kMeta, kCells, kRows, kRef, kCw, kMean, kSigma, kQ, kU, kSectionCount };
const char* const kSectionNames[kSectionCount] = {"meta", "cells", "rows", "ref", "cw", "mean", "sigma", "q", "u"};

struct Section {
  std::uint64_t offset;
  std::uint64_t bytes;
};

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint32_t grid[3];
  std::uint32_t observations;
  std::uint32_t components;
  std::uint32_t reserved0;
  std::uint64_t cells;
  double eps;
  double cos_clip;
  std::uint64_t file_bytes;
  Section sections[kSectionCount];
  std::uint64_t payload_checksum;  // XXH3-64 of the sections in order
  std::uint8_t pad[280];
  std::uint64_t header_checksum;  // XXH3-64 of the 504 bytes before it
};
static_assert(sizeof(Header) == 512);
constexpr char kMagic[8] = {'G', 'N', 'T', 'R', 'Y', 'P', 'C', 'A'};
constexpr std::uint64_t kAlign = 64;
constexpr std::size_t kMaxMetaEntries = 1 << 20;  // materials, components, held-out rows
constexpr std::size_t kMaxMetaText = 4096;        // a name or the source line, in bytes

// A number for an error message, as %g with 7 digits (float32 storage).
std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return buf;
}

std::uint64_t align_up(std::uint64_t v) { return (v + kAlign - 1) / kAlign * kAlign; }

Json rule_to_json(const SoftSpecularRule& r) {
  auto dir = [](const HalfDiff& h) {
    return Json{{"theta_h_deg", rad_to_deg(h.theta_h_rad)}, {"theta_d_deg", rad_to_deg(h.theta_d_rad)},
                {"phi_d_deg", rad_to_deg(h.phi_d_rad)}};
  };
  return Json{{"in_peak", dir(r.in_peak)}, {"out_of_peak", dir(r.out_of_peak)}, {"threshold", r.threshold}};
}

std::string meta_json(const TrainedModel& m) {
  const Eigen::VectorXd s2 = m.pca.sigma.array().square();
  const double total = s2.sum();
  std::vector<double> explained;
  for (Eigen::Index i = 0; i < s2.size(); ++i) explained.push_back(total > 0 ? s2(i) / total : 0.0);
  Json holdout = Json::array();
  for (const auto& h : m.holdout) holdout.push_back(Json{{"material", h.material}, {"rmse_by_k", h.rmse_by_k}});
  Json j{{"role", m.role},
         {"source", m.source},
         {"materials", m.materials},
         {"peak_ratio", m.peak_ratio},
         {"split_rule", rule_to_json(m.split_rule)},
         {"explained_variance", explained},
         {"holdout", holdout}};
  return j.dump();
}

// The metadata's members, each checked for presence, type and range: errors name the JSON pointer and
// the value ("metadata /split_rule/threshold = -1: must lie within ...").
class MetaNode {
 public:
  MetaNode(const Json& j, std::string pointer) : j_(j), pointer_(std::move(pointer)) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("metadata " + (pointer_.empty() ? std::string("/") : pointer_) + ": " + what);
  }
  MetaNode at(const char* key) const {
    if (!j_.is_object()) fail("must be an object, not " + json_excerpt(j_));
    const auto it = j_.find(key);
    if (it == j_.end()) MetaNode(j_, pointer_ + "/" + key).fail("missing");
    return {*it, pointer_ + "/" + key};
  }
  MetaNode at(std::size_t i) const { return {j_[i], pointer_ + "/" + std::to_string(i)}; }
  std::size_t size(std::size_t lo, std::size_t hi) const {
    if (!j_.is_array()) fail("must be an array, not " + json_excerpt(j_));
    if (j_.size() < lo || j_.size() > hi)
      fail("has " + std::to_string(j_.size()) + " entries, expected " +
           (lo == hi ? std::to_string(lo) : "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]"));
    return j_.size();
  }
  double number(double lo, double hi) const {
    if (!j_.is_number()) fail("must be a number, not " + json_excerpt(j_));
    const double v = j_.get<double>();
    if (!(v >= lo && v <= hi))
      fail(json_excerpt(j_) + " must lie within [" + g(lo) + ", " + g(hi) + "]");
    return v;
  }
  std::string string(std::size_t max_chars) const {
    if (!j_.is_string()) fail("must be a string, not " + json_excerpt(j_));
    const auto& v = j_.get_ref<const std::string&>();
    if (v.size() > max_chars) fail("longer than " + std::to_string(max_chars) + " bytes");
    return v;
  }
  std::vector<double> numbers(double lo, double hi, std::size_t max_count = kMaxMetaEntries) const {
    std::vector<double> v(size(0, max_count));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = at(i).number(lo, hi);
    return v;
  }

 private:
  const Json& j_;
  std::string pointer_;
};

HalfDiff direction_from_meta(const MetaNode& d) {
  return HalfDiff{deg_to_rad(d.at("theta_h_deg").number(0, 90)), deg_to_rad(d.at("theta_d_deg").number(0, 90)),
                  deg_to_rad(d.at("phi_d_deg").number(0, 360))};
}

ModelInfo info_from_json(const std::string& text) {
  const Json j = parse_json_input(text, "metadata");
  const MetaNode root(j, "");
  ModelInfo info;
  info.role = root.at("role").string(16);
  if (info.role != "all" && info.role != "soft" && info.role != "specular")
    root.at("role").fail("\"" + info.role + "\" must be one of: all, soft, specular");
  info.source = root.at("source").string(kMaxMetaText);
  const MetaNode materials = root.at("materials");
  for (std::size_t i = 0, n = materials.size(1, kMaxMetaEntries); i < n; ++i)
    info.materials.push_back(materials.at(i).string(kMaxMetaText));
  info.peak_ratio = root.at("peak_ratio").numbers(0, std::numeric_limits<double>::max());
  const MetaNode rule = root.at("split_rule");
  info.split_rule.in_peak = direction_from_meta(rule.at("in_peak"));
  info.split_rule.out_of_peak = direction_from_meta(rule.at("out_of_peak"));
  info.split_rule.threshold = rule.at("threshold").number(kMinSplitThreshold, kMaxSplitThreshold);
  info.explained_variance = root.at("explained_variance").numbers(0, 1);
  const MetaNode holdout = root.at("holdout");
  for (std::size_t i = 0, n = holdout.size(0, kMaxMetaEntries); i < n; ++i) {
    const MetaNode h = holdout.at(i);
    HoldoutProjection hp;
    hp.material = h.at("material").string(kMaxMetaText);
    const MetaNode rows = h.at("rmse_by_k");
    for (std::size_t r = 0, nr = rows.size(1, kMaxMetaEntries); r < nr; ++r) {
      rows.at(r).size(3, 3);
      const auto v = rows.at(r).numbers(0, 1e6, 3);
      hp.rmse_by_k.push_back({v[0], v[1], v[2]});
    }
    info.holdout.push_back(std::move(hp));
  }
  return info;
}

}  // namespace

std::uint64_t write_model(const std::filesystem::path& path, const TrainedModel& m) {
  const std::uint64_t p = m.cells.size(), k = static_cast<std::uint64_t>(m.pca.sigma.size());
  if (m.reference.size() != p || m.cos_weight.size() != p || m.mean.size() != p ||
      static_cast<std::uint64_t>(m.pca.q().rows()) != p || static_cast<std::uint64_t>(m.pca.q().cols()) != k)
    throw std::logic_error("write_model: inconsistent model arrays");
  std::vector<std::int32_t> rows(merl::kCells, -1);
  for (std::size_t r = 0; r < p; ++r) rows[m.cells[r]] = static_cast<std::int32_t>(r);
  const std::string meta = meta_json(m);

  const void* data[kSectionCount] = {meta.data(), m.cells.data(), rows.data(), m.reference.data(),
                                     m.cos_weight.data(), m.mean.data(), m.pca.sigma.data(), m.pca.q().data(),
                                     m.pca.u.data()};
  const std::uint64_t obs = m.materials.size() * 3;
  if (static_cast<std::uint64_t>(m.pca.u.rows()) != obs || static_cast<std::uint64_t>(m.pca.u.cols()) != k)
    throw std::logic_error("write_model: U is not observations x components");
  const std::uint64_t bytes[kSectionCount] = {meta.size(), p * 4, merl::kCells * 4, p * 4, p * 4, p * 4, k * 8, p * k * 4,
                                              obs * k * 8};

  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kModelFormatVersion;
  h.header_bytes = sizeof(Header);
  h.grid[0] = merl::kThetaHBins;
  h.grid[1] = merl::kThetaDBins;
  h.grid[2] = merl::kPhiDBins;
  h.observations = static_cast<std::uint32_t>(m.materials.size() * 3);
  h.components = static_cast<std::uint32_t>(k);
  h.cells = p;
  h.eps = m.mapping.eps;
  h.cos_clip = m.mapping.cos_clip;
  std::uint64_t off = sizeof(Header);
  Xxh3 payload;
  for (int s = 0; s < kSectionCount; ++s) {
    off = align_up(off);
    h.sections[s] = {off, bytes[s]};
    off += bytes[s];
    payload.update(data[s], bytes[s]);
  }
  h.file_bytes = off;
  h.payload_checksum = payload.value();
  h.header_checksum = xxh3_64(&h, offsetof(Header, header_checksum));

  OutputFile out(path, "model file");
  out.write(&h, sizeof h);
  std::uint64_t pos = sizeof h;
  static const char zeros[kAlign] = {};
  for (int s = 0; s < kSectionCount; ++s) {
    out.write(zeros, static_cast<std::size_t>(h.sections[s].offset - pos));
    out.write(data[s], static_cast<std::size_t>(bytes[s]));
    pos = h.sections[s].offset + bytes[s];
  }
  out.commit();
  return h.payload_checksum;
}

std::string reseal_model_bytes(std::string bytes) {
  if (bytes.size() < sizeof(Header)) return bytes;
  Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  Xxh3 payload;
  for (int s = 0; s < kSectionCount; ++s) {
    const Section& sec = h.sections[s];
    if (sec.offset <= bytes.size() && sec.bytes <= bytes.size() - sec.offset) payload.update(bytes.data() + sec.offset, sec.bytes);
  }
  h.payload_checksum = payload.value();
  h.header_checksum = xxh3_64(&h, offsetof(Header, header_checksum));
  std::memcpy(bytes.data(), &h, sizeof h);
  return bytes;
}

Model::Model(Model&& o) noexcept { *this = std::move(o); }

Model& Model::operator=(Model&& o) noexcept {
  if (this != &o) {
    unmap();
    path_ = std::move(o.path_);
    base_ = std::exchange(o.base_, nullptr);
    bytes_ = std::exchange(o.bytes_, 0);
    info_ = std::move(o.info_);
    mapping_ = o.mapping_;
    checksum_ = o.checksum_;
    observations_ = o.observations_;
    cells_ = o.cells_;
    rows_ = o.rows_;
    ref_ = o.ref_;
    cw_ = o.cw_;
    mean_ = o.mean_;
    sigma_ = o.sigma_;
    q_ = o.q_;
    u_ = o.u_;
  }
  return *this;
}

Model::~Model() { unmap(); }

void Model::unmap() {
  if (base_) ::munmap(base_, bytes_);
  base_ = nullptr;
}

std::string Model::checksum_hex() const { return hex64(checksum_); }

Eigen::Map<const RowMatrixXf> Model::q() const {
  return {q_, static_cast<Eigen::Index>(cells_.size()), static_cast<Eigen::Index>(sigma_.size())};
}

Eigen::Map<const Eigen::MatrixXd> Model::u() const {
  return {u_, static_cast<Eigen::Index>(observations_), static_cast<Eigen::Index>(sigma_.size())};
}

// The tables' values, beyond the checksum (which proves the file whole, not sane). Every bound
// follows from how training makes them (core/brdf/src/pca.cpp, training.cpp):
//   sigma     descending, sigma_1 <= kMaxMapped * 2 sqrt(p m) (|X - mu| <= 2 kMaxMapped),
//             sigma_1 >= kMinMappedRms sqrt(p m) (an RMS deviation float32 mapped values resolve), and
//             sigma_k >= 1e-5 sigma_1 (training keeps eigenvalues above 1e-10 of the largest)
//   explained sigma_i^2 / sum sigma^2, as written
//   ref       rho_ref in [0, kMaxBrdf];  cw in [cos_clip, 1] (eq. 2);  |mu| <= kMaxMapped (eq. 1)
//   Q = A U   |Q_ij| <= ||Q_j|| = sigma_j;   U has orthonormal columns: |U_ij| <= 1
void Model::check_tables(const Model& model) {
  const auto bad = [&](const std::string& what) {
    return InputError(model.path_.string() + ": not a valid model file: " + what);
  };
  const std::size_t p = model.cells_.size(), k = model.sigma_.size();
  const double m = model.observations_;
  constexpr double kSlack = 1e-3;  // float32 storage and summation order
  const std::span<const double> sigma = model.sigma_;
  for (std::size_t i = 0; i < k; ++i)
    if (!std::isfinite(sigma[i]) || !(sigma[i] > 0) || (i > 0 && sigma[i] > sigma[i - 1]))
      throw bad("singular values not positive, finite and descending at " + std::to_string(i) + " (" +
                g(sigma[i]) + ")");
  if (sigma[0] > 2 * kMaxMapped * std::sqrt(p * m))
    throw bad("singular value " + g(sigma[0]) + " beyond what " + std::to_string(p) + " cells of mapped values in [-" +
              g(kMaxMapped) + ", " + g(kMaxMapped) + "] can give");
  if (sigma[0] < kMinMappedRms * std::sqrt(p * m))
    throw bad("singular value " + g(sigma[0]) + " below " + g(kMinMappedRms) + " sqrt(cells x observations) = " +
              g(kMinMappedRms * std::sqrt(p * m)) + ": the materials would differ by less than float32 resolves");
  if (sigma[k - 1] < kMinSigmaRatio * sigma[0])
    throw bad("singular value " + std::to_string(k - 1) + " is " + g(sigma[k - 1]) + ", below " +
              g(kMinSigmaRatio) + " of the first (" + g(sigma[0]) + "): training never keeps it");
  double total = 0;
  for (double v : sigma) total += v * v;
  for (std::size_t i = 0; i < k; ++i)
    if (std::abs(model.info_.explained_variance[i] - sigma[i] * sigma[i] / total) > kSlack)
      throw bad("metadata: explained variance " + g(model.info_.explained_variance[i]) + " of component " +
                std::to_string(i) + " disagrees with its singular value (" + g(sigma[i] * sigma[i] / total) + ")");
  const double cw_lo = model.mapping_.cos_clip * (1 - kSlack), cw_hi = 1 + kSlack;
  for (std::size_t r = 0; r < p; ++r) {
    if (!(model.ref_[r] >= 0 && model.ref_[r] <= kMaxBrdf))
      throw bad("reference " + g(model.ref_[r]) + " at row " + std::to_string(r) + " outside [0, " + g(kMaxBrdf) + "]");
    if (!(model.cw_[r] >= cw_lo && model.cw_[r] <= cw_hi))
      throw bad("cosine weight " + g(model.cw_[r]) + " at row " + std::to_string(r) + " outside [cos clip, 1]");
    if (!(std::abs(model.mean_[r]) <= kMaxMapped))
      throw bad("mean " + g(model.mean_[r]) + " at row " + std::to_string(r) + " outside [-" +
                g(kMaxMapped) + ", " + g(kMaxMapped) + "]");
  }
  std::vector<float> q_max(k);
  for (std::size_t i = 0; i < k; ++i) q_max[i] = static_cast<float>(sigma[i] * (1 + kSlack));
  for (std::size_t r = 0; r < p; ++r) {
    const float* row = model.q_ + r * k;
    for (std::size_t i = 0; i < k; ++i)
      if (!(std::abs(row[i]) <= q_max[i]))
        throw bad("Q(" + std::to_string(r) + ", " + std::to_string(i) + ") = " + g(row[i]) +
                  " beyond its component's singular value " + g(sigma[i]));
  }
  for (std::size_t v = 0; v < static_cast<std::size_t>(m) * k; ++v)
    if (!(std::abs(model.u_[v]) <= 1 + kSlack))
      throw bad("U entry " + std::to_string(v) + " = " + g(model.u_[v]) + " outside [-1, 1] (orthonormal columns)");
}

namespace {

InputError bad_model(const std::filesystem::path& path, const std::string& what) {
  return InputError(path.string() + ": not a valid model file: " + what);
}

// The whole file mapped read-only; `size` its length (at least a header).
void* map_model_file(const std::filesystem::path& path, std::size_t& size, struct stat& st) {
  const std::string where = path.string();
  check_input_file(path, kMaxModelBytes, "model file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw InputError(where + ": cannot open model file: " + std::strerror(errno));
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(where + ": model file: not a regular file");
  }
  size = static_cast<std::size_t>(st.st_size);
  if (size < sizeof(Header)) {
    ::close(fd);
    throw bad_model(path, "only " + std::to_string(size) + " bytes, the header alone is " + std::to_string(sizeof(Header)));
  }
  void* base = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (base == MAP_FAILED) throw InputError(where + ": mmap failed: " + std::strerror(errno));
  return base;
}

// Magic, version, header checksum, grid, size and parameters.
void check_header(const Header& h, std::size_t size, const std::filesystem::path& path) {
  auto bad = [&](const std::string& what) { return bad_model(path, what); };
  if (std::memcmp(h.magic, kMagic, 8) != 0) throw bad("wrong magic (not a gantry PCA model)");
  if (h.version < kModelFormatVersion)
    throw bad("format version " + std::to_string(h.version) + ", written by an older build; this build reads version " +
              std::to_string(kModelFormatVersion) + ": train it again (brdf train)");
  if (h.version != kModelFormatVersion)
    throw bad("format version " + std::to_string(h.version) + ", this build reads version " +
              std::to_string(kModelFormatVersion));
  if (h.header_checksum != xxh3_64(&h, offsetof(Header, header_checksum))) throw bad("header checksum mismatch");
  if (h.header_bytes != sizeof(Header)) throw bad("header size " + std::to_string(h.header_bytes));
  if (h.grid[0] != merl::kThetaHBins || h.grid[1] != merl::kThetaDBins || h.grid[2] != merl::kPhiDBins)
    throw bad("grid " + std::to_string(h.grid[0]) + " x " + std::to_string(h.grid[1]) + " x " +
              std::to_string(h.grid[2]) + ", expected 90 x 90 x 180");
  if (h.file_bytes != size)
    throw bad("file is " + std::to_string(size) + " bytes, header says " + std::to_string(h.file_bytes) +
              (size < h.file_bytes ? " (truncated)" : " (trailing data)"));
  const std::uint64_t p = h.cells, k = h.components;
  if (p == 0 || p > merl::kCells) throw bad("cell count " + std::to_string(p) + " outside [1, 1458000]");
  if (k == 0 || k >= h.observations) throw bad("components " + std::to_string(k) + " for " +
                                               std::to_string(h.observations) + " observations");
  if (!(h.eps >= kMinMappingEps && h.eps <= kMaxMappingEps))
    throw bad("eps " + g(h.eps) + " outside [" + g(kMinMappingEps) + ", " + g(kMaxMappingEps) + "]");
  if (!(h.cos_clip >= kMinCosClip && h.cos_clip <= 1))
    throw bad("cos clip " + g(h.cos_clip) + " outside [" + g(kMinCosClip) + ", 1]");
}

// Every section inside the file at its exact size, and (`payload`) the payload checksum.
void check_sections(const Header& h, const unsigned char* bytes, std::size_t size, const std::filesystem::path& path, bool payload) {
  const std::uint64_t p = h.cells, k = h.components;
  const std::uint64_t want[kSectionCount] = {0, p * 4, merl::kCells * 4, p * 4, p * 4, p * 4, k * 8, p * k * 4,
                                             std::uint64_t{h.observations} * k * 8};
  for (int s = 0; s < kSectionCount; ++s) {
    const Section& sec = h.sections[s];
    if (sec.offset % kAlign != 0 || sec.offset < sizeof(Header) || sec.offset > size || sec.bytes > size - sec.offset)
      throw bad_model(path, std::string("section ") + kSectionNames[s] + " out of the file's bounds");
    if (s != kMeta && sec.bytes != want[s])
      throw bad_model(path, std::string("section ") + kSectionNames[s] + " has " + std::to_string(sec.bytes) + " bytes, expected " +
                                std::to_string(want[s]));
  }
  if (!payload) return;
  Xxh3 c;
  for (int s = 0; s < kSectionCount; ++s) c.update(bytes + h.sections[s].offset, h.sections[s].bytes);
  if (c.value() != h.payload_checksum) throw bad_model(path, "payload checksum mismatch (corrupt data)");
}

// The metadata's lists against the header's counts.
void check_metadata(const ModelInfo& info, const Header& h, const std::filesystem::path& path) {
  auto bad = [&](const std::string& what) { return bad_model(path, what); };
  const std::uint64_t k = h.components;
  if (info.materials.size() * 3 != h.observations)
    throw bad("metadata lists " + std::to_string(info.materials.size()) + " materials for " +
              std::to_string(h.observations) + " observations");
  if (info.peak_ratio.size() != info.materials.size())
    throw bad("metadata has " + std::to_string(info.peak_ratio.size()) + " peak ratios for " +
              std::to_string(info.materials.size()) + " materials");
  if (info.explained_variance.size() != k)
    throw bad("metadata has " + std::to_string(info.explained_variance.size()) + " explained variances for " +
              std::to_string(k) + " components");
  for (const auto& ho : info.holdout)
    if (ho.rmse_by_k.size() != k + 1)
      throw bad("metadata: " + std::to_string(ho.rmse_by_k.size()) + " held-out errors of " + ho.material + ", expected " +
                std::to_string(k + 1) + " (0 to " + std::to_string(k) + " components)");
}

}  // namespace

void Model::check_index_tables(const Model& model) {
  const std::size_t p = model.cells_.size();
  std::size_t mapped_rows = 0;
  for (std::size_t l = 0; l < merl::kCells; ++l) {
    const std::int32_t r = model.rows_[l];
    if (r < -1 || r >= static_cast<std::int32_t>(p))
      throw bad_model(model.path_, "row table entry out of range at cell " + std::to_string(l));
    mapped_rows += r >= 0;
  }
  if (mapped_rows != p)
    throw bad_model(model.path_, "row table maps " + std::to_string(mapped_rows) + " cells, expected " + std::to_string(p));
  for (std::size_t r = 0; r < p; ++r) {
    const std::uint32_t c = model.cells_[r];
    if (c >= merl::kCells || (r > 0 && c <= model.cells_[r - 1]) || model.rows_[c] != static_cast<std::int32_t>(r))
      throw bad_model(model.path_, "cell table inconsistent at row " + std::to_string(r));
  }
}

Model Model::open(const std::filesystem::path& path, const VerifiedFiles* trusted) {
  std::size_t size = 0;
  struct stat st {};
  void* base = map_model_file(path, size, st);
  Model model;
  model.path_ = path;
  model.base_ = base;
  model.bytes_ = size;
  const auto* bytes = static_cast<const unsigned char*>(base);
  Header h;
  std::memcpy(&h, bytes, sizeof h);
  check_header(h, size, path);
  const std::string fingerprint = "gantry PCA model " + std::to_string(h.version) + " " + hex64(h.payload_checksum);
  const bool known = trusted && trusted->verified(path, st, fingerprint);
  check_sections(h, bytes, size, path, !known);
  auto at = [&](int s) { return bytes + h.sections[s].offset; };
  try {
    model.info_ = info_from_json(std::string(reinterpret_cast<const char*>(at(kMeta)), h.sections[kMeta].bytes));
  } catch (const InputError& e) {
    throw bad_model(path, e.what());
  }
  check_metadata(model.info_, h, path);
  const std::uint64_t p = h.cells, k = h.components;
  model.mapping_ = {h.eps, h.cos_clip};
  model.checksum_ = h.payload_checksum;
  model.observations_ = static_cast<int>(h.observations);
  model.cells_ = {reinterpret_cast<const std::uint32_t*>(at(kCells)), p};
  model.rows_ = {reinterpret_cast<const std::int32_t*>(at(kRows)), merl::kCells};
  model.ref_ = {reinterpret_cast<const float*>(at(kRef)), p};
  model.cw_ = {reinterpret_cast<const float*>(at(kCw)), p};
  model.mean_ = {reinterpret_cast<const float*>(at(kMean)), p};
  model.sigma_ = {reinterpret_cast<const double*>(at(kSigma)), k};
  model.q_ = reinterpret_cast<const float*>(at(kQ));
  model.u_ = reinterpret_cast<const double*>(at(kU));
  check_index_tables(model);
  if (!known) check_tables(model);
  if (trusted && !known) trusted->record(path, st, fingerprint);
  note_input(path);
  return model;
}

}  // namespace brdf
