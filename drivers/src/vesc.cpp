#include "cella/drivers/vesc.hpp"

#include <cmath>
#include <cstring>

#include "cella/drivers/byte_order.hpp"
#include "cella/drivers/crc16.hpp"

namespace cella::drivers::vesc {

namespace {

using CanResult = Result<port::CanFrame, VescError>;

// How the firmware's sender multiplies: comm_can_set_duty/current/... use `value * 1e5`
// etc. with a double literal; the *_rel and handbrake ones use buffer_append_float32, a float
// multiply. Only TowardZeroLikeFirmware needs the distinction.
enum class Multiply : std::uint8_t { Double, Float };

Result<std::int32_t, VescError> scale(float v, double s, Multiply m, Rounding r) {
  if (!std::isfinite(v)) return Result<std::int32_t, VescError>::fail(VescError::NotFinite);
  const double x = (m == Multiply::Float && r == Rounding::TowardZeroLikeFirmware)
                       ? static_cast<double>(v * static_cast<float>(s))
                       : static_cast<double>(v) * s;
  if (!(x > -2147483648.0 && x < 2147483647.0))
    return Result<std::int32_t, VescError>::fail(VescError::OutOfRange);
  double q = x;
  if (r == Rounding::Nearest) q = x >= 0.0 ? x + 0.5 : x - 0.5;  // the cast below truncates
  if (!(q > -2147483649.0 && q < 2147483648.0))
    return Result<std::int32_t, VescError>::fail(VescError::OutOfRange);
  return Result<std::int32_t, VescError>::ok(static_cast<std::int32_t>(q));
}

CanResult frame_i32(std::uint8_t controller_id, PacketId packet, Result<std::int32_t, VescError> value) {
  if (!value) return CanResult::fail(value.error());
  port::CanFrame f;
  f.extended = true;
  f.id = (static_cast<std::uint32_t>(packet) << 8) | controller_id;
  f.dlc = 4;
  put_i32_be(f.data, value.value());
  return CanResult::ok(f);
}

bool within(float v, float max_abs) {
  return std::isfinite(v) && std::fabs(v) <= max_abs;
}

}  // namespace

CanResult set_duty(std::uint8_t controller_id, float duty, Rounding r, const Limits& lim) {
  if (!std::isfinite(duty)) return CanResult::fail(VescError::NotFinite);
  if (!within(duty, lim.max_abs_duty)) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetDuty, scale(duty, 1e5, Multiply::Double, r));
}

CanResult set_current(std::uint8_t controller_id, float amps, Rounding r, const Limits& lim) {
  if (!std::isfinite(amps)) return CanResult::fail(VescError::NotFinite);
  if (!within(amps, lim.max_abs_current_a)) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetCurrent, scale(amps, 1e3, Multiply::Double, r));
}

CanResult set_current_brake(std::uint8_t controller_id, float amps, Rounding r, const Limits& lim) {
  if (!std::isfinite(amps)) return CanResult::fail(VescError::NotFinite);
  if (amps < 0.0f || !within(amps, lim.max_abs_current_a)) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetCurrentBrake, scale(amps, 1e3, Multiply::Double, r));
}

CanResult set_rpm(std::uint8_t controller_id, float erpm, Rounding r, const Limits& lim) {
  if (!std::isfinite(erpm)) return CanResult::fail(VescError::NotFinite);
  if (!within(erpm, lim.max_abs_erpm)) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetRpm, scale(erpm, 1.0, Multiply::Double, r));
}

CanResult set_pos(std::uint8_t controller_id, float degrees, Rounding r) {
  if (!std::isfinite(degrees)) return CanResult::fail(VescError::NotFinite);
  if (degrees < 0.0f || degrees >= 360.0f) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetPos, scale(degrees, 1e6, Multiply::Double, r));
}

CanResult set_current_rel(std::uint8_t controller_id, float rel, float off_delay_s, Rounding r) {
  if (!std::isfinite(rel) || !std::isfinite(off_delay_s)) return CanResult::fail(VescError::NotFinite);
  if (!within(rel, 1.0f)) return CanResult::fail(VescError::OutOfRange);
  CanResult f = frame_i32(controller_id, PacketId::SetCurrentRel, scale(rel, 1e5, Multiply::Float, r));
  if (!f || off_delay_s < 0.0f) return f;
  const auto delay = scale(off_delay_s, 1e3, Multiply::Float, r);
  if (!delay || delay.value() > 32767) return CanResult::fail(VescError::OutOfRange);
  put_i16_be(f.value().data + 4, static_cast<std::int16_t>(delay.value()));
  f.value().dlc = 6;
  return f;
}

CanResult set_current_brake_rel(std::uint8_t controller_id, float rel, Rounding r) {
  if (!std::isfinite(rel)) return CanResult::fail(VescError::NotFinite);
  if (rel < 0.0f || rel > 1.0f) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetCurrentBrakeRel, scale(rel, 1e5, Multiply::Float, r));
}

CanResult set_current_handbrake(std::uint8_t controller_id, float amps, Rounding r, const Limits& lim) {
  if (!std::isfinite(amps)) return CanResult::fail(VescError::NotFinite);
  if (amps < 0.0f || !within(amps, lim.max_abs_current_a)) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, PacketId::SetCurrentHandbrake, scale(amps, 1e3, Multiply::Float, r));
}

Result<StatusFrame, VescError> decode_status(const port::CanFrame& frame) {
  using R = Result<StatusFrame, VescError>;
  if (!frame.extended || frame.id > port::CanFrame::kMaxExtendedId) return R::fail(VescError::NotVesc);
  const std::uint32_t packet = frame.id >> 8;
  StatusFrame s;
  s.controller_id = static_cast<std::uint8_t>(frame.id & 0xFFu);
  const std::uint8_t* d = frame.data;
  switch (packet) {
    case 9:
      s.packet = PacketId::Status1;
      s.erpm = static_cast<float>(get_i32_be(d));
      s.current_a = static_cast<float>(get_i16_be(d + 4)) / 10.0f;
      s.duty = static_cast<float>(get_i16_be(d + 6)) / 1000.0f;
      break;
    case 14:
      s.packet = PacketId::Status2;
      s.amp_hours = static_cast<float>(get_i32_be(d)) / 1e4f;
      s.amp_hours_charged = static_cast<float>(get_i32_be(d + 4)) / 1e4f;
      break;
    case 15:
      s.packet = PacketId::Status3;
      s.watt_hours = static_cast<float>(get_i32_be(d)) / 1e4f;
      s.watt_hours_charged = static_cast<float>(get_i32_be(d + 4)) / 1e4f;
      break;
    case 16:
      s.packet = PacketId::Status4;
      s.temp_fet_c = static_cast<float>(get_i16_be(d)) / 10.0f;
      s.temp_motor_c = static_cast<float>(get_i16_be(d + 2)) / 10.0f;
      s.current_in_a = static_cast<float>(get_i16_be(d + 4)) / 10.0f;
      s.pid_pos_deg = static_cast<float>(get_i16_be(d + 6)) / 50.0f;
      break;
    case 27:
      s.packet = PacketId::Status5;
      s.tachometer = get_i32_be(d);
      s.v_in_v = static_cast<float>(get_i16_be(d + 4)) / 10.0f;
      break;
    case 58:
      s.packet = PacketId::Status6;
      s.adc1_v = static_cast<float>(get_i16_be(d)) / 1e3f;
      s.adc2_v = static_cast<float>(get_i16_be(d + 2)) / 1e3f;
      s.adc3_v = static_cast<float>(get_i16_be(d + 4)) / 1e3f;
      s.ppm = static_cast<float>(get_i16_be(d + 6)) / 1e3f;
      break;
    default:
      return R::fail(VescError::NotVesc);
  }
  if (frame.dlc != 8) return R::fail(VescError::BadLength);
  return R::ok(s);
}

bool Telemetry::update(const port::CanFrame& frame, std::uint8_t controller_id) {
  const auto r = decode_status(frame);
  if (!r || r.value().controller_id != controller_id) return false;
  const StatusFrame& s = r.value();
  switch (s.packet) {
    case PacketId::Status1:
      latest.erpm = s.erpm, latest.current_a = s.current_a, latest.duty = s.duty;
      seen_mask |= 1u << 0;
      break;
    case PacketId::Status2:
      latest.amp_hours = s.amp_hours, latest.amp_hours_charged = s.amp_hours_charged;
      seen_mask |= 1u << 1;
      break;
    case PacketId::Status3:
      latest.watt_hours = s.watt_hours, latest.watt_hours_charged = s.watt_hours_charged;
      seen_mask |= 1u << 2;
      break;
    case PacketId::Status4:
      latest.temp_fet_c = s.temp_fet_c, latest.temp_motor_c = s.temp_motor_c;
      latest.current_in_a = s.current_in_a, latest.pid_pos_deg = s.pid_pos_deg;
      seen_mask |= 1u << 3;
      break;
    case PacketId::Status5:
      latest.tachometer = s.tachometer, latest.v_in_v = s.v_in_v;
      seen_mask |= 1u << 4;
      break;
    default:
      latest.adc1_v = s.adc1_v, latest.adc2_v = s.adc2_v, latest.adc3_v = s.adc3_v, latest.ppm = s.ppm;
      seen_mask |= 1u << 5;
      break;
  }
  latest.controller_id = controller_id;
  latest.packet = s.packet;
  ++frames;
  return true;
}

std::size_t uart_packet(const std::uint8_t* payload, std::size_t n, std::uint8_t* out, std::size_t cap) {
  if (n > 255 || cap < n + 5) return 0;
  out[0] = 0x02;
  out[1] = static_cast<std::uint8_t>(n);
  std::memcpy(out + 2, payload, n);
  const std::uint16_t crc = crc16_xmodem(payload, n);
  out[2 + n] = static_cast<std::uint8_t>(crc >> 8);
  out[3 + n] = static_cast<std::uint8_t>(crc);
  out[4 + n] = 0x03;
  return n + 5;
}

}  // namespace cella::drivers::vesc
