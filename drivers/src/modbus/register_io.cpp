#include <algorithm>

#include "drive_protocol.h"

namespace gantry::drivers {

hw::Result<std::vector<std::uint32_t>> read_values(ModbusLink& link, WordOrder order, const std::vector<Register>& regs) {
  constexpr int kMaxSpan = 125;
  int lo = 0x10000, hi = -1;
  for (const auto& r : regs)
    if (r.present()) {
      lo = std::min(lo, r.address);
      hi = std::max(hi, r.address + r.words - 1);
    }
  std::vector<std::uint32_t> out(regs.size(), 0);
  if (hi < 0) return out;
  auto take = [&](const Register& r, const std::uint16_t* w) -> std::uint32_t {
    if (r.words == 2) return unpack32(w, order);
    return r.is_signed ? static_cast<std::uint32_t>(static_cast<std::int32_t>(static_cast<std::int16_t>(w[0]))) : w[0];
  };
  if (hi - lo + 1 <= kMaxSpan) {
    auto v = link.read(lo, hi - lo + 1);
    if (!v) return v.fault();
    for (std::size_t i = 0; i < regs.size(); ++i)
      if (regs[i].present()) out[i] = take(regs[i], v->data() + (regs[i].address - lo));
    return out;
  }
  for (std::size_t i = 0; i < regs.size(); ++i) {
    if (!regs[i].present()) continue;
    auto v = link.read(regs[i].address, regs[i].words);
    if (!v) return v.fault();
    out[i] = take(regs[i], v->data());
  }
  return out;
}

hw::Status write_value(ModbusLink& link, WordOrder order, const Register& r, std::uint32_t value) {
  if (!r.present()) std::abort();
  if (r.words == 2) {
    const auto w = pack32(value, order);
    return link.write(r.address, {w[0], w[1]});
  }
  return link.write(r.address, {static_cast<std::uint16_t>(value & 0xffff)});
}

}  // namespace gantry::drivers
