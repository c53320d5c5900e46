#include "brdf/model_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include <nlohmann/json.hpp>

#include "brdf/checksum.h"
#include "brdf/error.h"
#include "brdf/input_file.h"
#include "brdf/merl_grid.h"
#include "brdf/output_file.h"
#include "brdf/units.h"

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

std::uint64_t align_up(std::uint64_t v) { return (v + kAlign - 1) / kAlign * kAlign; }

Json rule_to_json(const SoftSpecularRule& r) {
  auto dir = [](const HalfDiff& h) {
    return Json{{"theta_h_deg", rad_to_deg(h.theta_h_rad)}, {"theta_d_deg", rad_to_deg(h.theta_d_rad)},
                {"phi_d_deg", rad_to_deg(h.phi_d_rad)}};
  };
  return Json{{"in_peak", dir(r.in_peak)}, {"out_of_peak", dir(r.out_of_peak)}, {"threshold", r.threshold}};
}

SoftSpecularRule rule_from_json(const Json& j) {
  auto dir = [](const Json& d) {
    return HalfDiff{deg_to_rad(d.at("theta_h_deg").get<double>()), deg_to_rad(d.at("theta_d_deg").get<double>()),
                    deg_to_rad(d.at("phi_d_deg").get<double>())};
  };
  SoftSpecularRule r;
  r.in_peak = dir(j.at("in_peak"));
  r.out_of_peak = dir(j.at("out_of_peak"));
  r.threshold = j.at("threshold").get<double>();
  return r;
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

ModelInfo info_from_json(const std::string& text) {
  const Json j = parse_json_input(text, "metadata");
  ModelInfo info;
  info.role = j.at("role").get<std::string>();
  info.source = j.at("source").get<std::string>();
  info.materials = j.at("materials").get<std::vector<std::string>>();
  info.peak_ratio = j.at("peak_ratio").get<std::vector<double>>();
  info.split_rule = rule_from_json(j.at("split_rule"));
  info.explained_variance = j.at("explained_variance").get<std::vector<double>>();
  for (const auto& h : j.at("holdout"))
    info.holdout.push_back({h.at("material").get<std::string>(), h.at("rmse_by_k").get<std::vector<std::array<double, 3>>>()});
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

Model Model::open(const std::filesystem::path& path) {
  const std::string where = path.string();
  auto bad = [&](const std::string& what) { return InputError(where + ": not a valid model file: " + what); };
  check_input_file(path, kMaxModelBytes, "model file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw InputError(where + ": cannot open model file: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(where + ": model file: not a regular file");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size < sizeof(Header)) {
    ::close(fd);
    throw bad("only " + std::to_string(size) + " bytes, the header alone is " + std::to_string(sizeof(Header)));
  }
  void* base = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (base == MAP_FAILED) throw InputError(where + ": mmap failed: " + std::strerror(errno));

  Model model;
  model.path_ = path;
  model.base_ = base;
  model.bytes_ = size;
  const auto* bytes = static_cast<const unsigned char*>(base);
  Header h;
  std::memcpy(&h, bytes, sizeof h);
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
  if (!(h.eps > 0) || !(h.cos_clip > 0) || !std::isfinite(h.eps) || !std::isfinite(h.cos_clip))
    throw bad("eps or cos clip not positive");
  const std::uint64_t want[kSectionCount] = {0, p * 4, merl::kCells * 4, p * 4, p * 4, p * 4, k * 8, p * k * 4,
                                             std::uint64_t{h.observations} * k * 8};
  for (int s = 0; s < kSectionCount; ++s) {
    const Section& sec = h.sections[s];
    if (sec.offset % kAlign != 0 || sec.offset < sizeof(Header) || sec.offset > size || sec.bytes > size - sec.offset)
      throw bad(std::string("section ") + kSectionNames[s] + " out of the file's bounds");
    if (s != kMeta && sec.bytes != want[s])
      throw bad(std::string("section ") + kSectionNames[s] + " has " + std::to_string(sec.bytes) + " bytes, expected " +
                std::to_string(want[s]));
  }
  {
    Xxh3 c;
    for (int s = 0; s < kSectionCount; ++s) c.update(bytes + h.sections[s].offset, h.sections[s].bytes);
    if (c.value() != h.payload_checksum) throw bad("payload checksum mismatch (corrupt data)");
  }
  auto at = [&](int s) { return bytes + h.sections[s].offset; };
  try {
    model.info_ = info_from_json(std::string(reinterpret_cast<const char*>(at(kMeta)), h.sections[kMeta].bytes));
  } catch (const std::exception& e) {
    throw bad(std::string("metadata: ") + e.what());
  }
  const ModelInfo& info = model.info_;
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
    if (ho.rmse_by_k.size() > k + 1) throw bad("metadata: held-out errors of " + ho.material + " beyond the components");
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
  std::size_t mapped_rows = 0;
  for (std::size_t l = 0; l < merl::kCells; ++l) {
    const std::int32_t r = model.rows_[l];
    if (r < -1 || r >= static_cast<std::int32_t>(p)) throw bad("row table entry out of range at cell " + std::to_string(l));
    mapped_rows += r >= 0;
  }
  if (mapped_rows != p) throw bad("row table maps " + std::to_string(mapped_rows) + " cells, expected " + std::to_string(p));
  for (std::size_t r = 0; r < p; ++r) {
    const std::uint32_t c = model.cells_[r];
    if (c >= merl::kCells || (r > 0 && c <= model.cells_[r - 1]) || model.rows_[c] != static_cast<std::int32_t>(r))
      throw bad("cell table inconsistent at row " + std::to_string(r));
  }
  for (std::uint64_t i = 0; i < k; ++i)
    if (!(model.sigma_[i] > 0) || !std::isfinite(model.sigma_[i]) || (i > 0 && model.sigma_[i] > model.sigma_[i - 1]))
      throw bad("singular values not positive, finite and descending at " + std::to_string(i));
  for (std::size_t r = 0; r < p; ++r)
    if (!(model.ref_[r] >= 0) || !std::isfinite(model.ref_[r]) || !(model.cw_[r] > 0) || !std::isfinite(model.cw_[r]) ||
        !std::isfinite(model.mean_[r]))
      throw bad("reference, weight or mean out of range at row " + std::to_string(r));
  note_input(path);
  return model;
}

}  // namespace brdf
