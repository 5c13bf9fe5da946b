// Fuzzes the VESC status decoder with arbitrary frames (and the command encoders with
// arbitrary floats): never a crash, a decoded status is always a status id with dlc 8 and
// finite values; an encoded command is always one valid 4-byte extended frame.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cella/drivers/vesc.hpp"

namespace vesc = cella::drivers::vesc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 14) return 0;
  cella::port::CanFrame f;
  f.extended = (data[0] & 1u) != 0;
  std::uint32_t id = 0;
  std::memcpy(&id, data + 1, 4);
  f.id = (data[0] & 2u) ? id & 0x1FFFFFFFu
                        : ((id & 0x3Fu) << 8) | (id >> 24);  // half the time near the status ids
  f.dlc = static_cast<std::uint8_t>(data[5] % 9u);
  std::memcpy(f.data, data + 6, 8);
  const auto r = vesc::decode_status(f);
  if (r) {
    const vesc::StatusFrame& s = r.value();
    if (!f.extended || f.dlc != 8 || (f.id >> 8) != static_cast<std::uint32_t>(s.packet)) std::abort();
    const float v[] = {s.erpm,       s.current_a,   s.duty,   s.amp_hours, s.watt_hours,
                       s.temp_fet_c, s.pid_pos_deg, s.v_in_v, s.adc1_v,    s.ppm};
    for (float x : v) {
      if (!std::isfinite(x)) std::abort();
    }
  }
  float x = 0.0f;
  std::memcpy(&x, data + 2, 4);
  const vesc::Rounding rounding =
      (data[0] & 4u) ? vesc::Rounding::Nearest : vesc::Rounding::TowardZeroLikeFirmware;
  const cella::Result<cella::port::CanFrame, vesc::VescError> cmds[] = {
      vesc::set_duty(data[1], x, rounding),          vesc::set_current(data[1], x, rounding),
      vesc::set_current_brake(data[1], x, rounding), vesc::set_rpm(data[1], x, rounding),
      vesc::set_pos(data[1], x, rounding),           vesc::set_current_rel(data[1], x, -1.0f, rounding),
  };
  for (const auto& c : cmds) {
    if (!c) {
      if (std::isfinite(x) && std::fabs(x) < 0.5f && c.error() != vesc::VescError::OutOfRange) std::abort();
      continue;
    }
    if (!std::isfinite(x) || !c.value().extended || c.value().dlc != 4 || !c.value().valid()) std::abort();
    if ((c.value().id & 0xFFu) != data[1]) std::abort();
  }
  return 0;
}
