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

// One setpoint command: accepted values lie in [lo, hi] ([lo, hi) when hi_open); NaN and Inf
// are refused before the range is looked at.
struct Command {
  PacketId packet;
  double scale;
  Multiply multiply;
  float lo;
  float hi;
  bool hi_open = false;
};

CanResult encode(std::uint8_t controller_id, float v, const Command& c, Rounding r) {
  if (!std::isfinite(v)) return CanResult::fail(VescError::NotFinite);
  if (!(v >= c.lo && (c.hi_open ? v < c.hi : v <= c.hi))) return CanResult::fail(VescError::OutOfRange);
  return frame_i32(controller_id, c.packet, scale(v, c.scale, c.multiply, r));
}

// Where each status packet's fields sit: big-endian int32 (wide) or int16 at `offset`,
// divided by `divisor`; `integer` fields (the tachometer) are stored as read.
struct StatusField {
  float StatusFrame::*real;
  std::int32_t StatusFrame::*integer;
  std::uint8_t offset;
  bool wide;
  float divisor;
};
struct StatusLayout {
  PacketId packet;
  std::uint8_t count;
  StatusField fields[4];
};
constexpr StatusLayout kStatusLayouts[] = {
    {PacketId::Status1,
     3,
     {{&StatusFrame::erpm, nullptr, 0, true, 1.0f},
      {&StatusFrame::current_a, nullptr, 4, false, 10.0f},
      {&StatusFrame::duty, nullptr, 6, false, 1000.0f}}},
    {PacketId::Status2,
     2,
     {{&StatusFrame::amp_hours, nullptr, 0, true, 1e4f},
      {&StatusFrame::amp_hours_charged, nullptr, 4, true, 1e4f}}},
    {PacketId::Status3,
     2,
     {{&StatusFrame::watt_hours, nullptr, 0, true, 1e4f},
      {&StatusFrame::watt_hours_charged, nullptr, 4, true, 1e4f}}},
    {PacketId::Status4,
     4,
     {{&StatusFrame::temp_fet_c, nullptr, 0, false, 10.0f},
      {&StatusFrame::temp_motor_c, nullptr, 2, false, 10.0f},
      {&StatusFrame::current_in_a, nullptr, 4, false, 10.0f},
      {&StatusFrame::pid_pos_deg, nullptr, 6, false, 50.0f}}},
    {PacketId::Status5,
     2,
     {{nullptr, &StatusFrame::tachometer, 0, true, 1.0f}, {&StatusFrame::v_in_v, nullptr, 4, false, 10.0f}}},
    {PacketId::Status6,
     4,
     {{&StatusFrame::adc1_v, nullptr, 0, false, 1e3f},
      {&StatusFrame::adc2_v, nullptr, 2, false, 1e3f},
      {&StatusFrame::adc3_v, nullptr, 4, false, 1e3f},
      {&StatusFrame::ppm, nullptr, 6, false, 1e3f}}},
};

// The layout of status packet `packet` and its index k (STATUS k+1's seen bit); null if none.
const StatusLayout* find_status(std::uint32_t packet, std::uint8_t& index) {
  for (std::uint8_t k = 0; k < sizeof kStatusLayouts / sizeof kStatusLayouts[0]; ++k) {
    if (static_cast<std::uint32_t>(kStatusLayouts[k].packet) == packet) {
      index = k;
      return &kStatusLayouts[k];
    }
  }
  return nullptr;
}

// Copies the fields of `layout` from `from` to `to`.
void copy_fields(const StatusLayout& layout, const StatusFrame& from, StatusFrame& to) {
  for (std::uint8_t i = 0; i < layout.count; ++i) {
    const StatusField& f = layout.fields[i];
    if (f.integer != nullptr) {
      to.*f.integer = from.*f.integer;
    } else {
      to.*f.real = from.*f.real;
    }
  }
}

}  // namespace

CanResult set_duty(std::uint8_t controller_id, float duty, Rounding r, const Limits& lim) {
  return encode(controller_id, duty,
                {PacketId::SetDuty, 1e5, Multiply::Double, -lim.max_abs_duty, lim.max_abs_duty}, r);
}

CanResult set_current(std::uint8_t controller_id, float amps, Rounding r, const Limits& lim) {
  const float max = lim.max_abs_current_a;
  return encode(controller_id, amps, {PacketId::SetCurrent, 1e3, Multiply::Double, -max, max}, r);
}

CanResult set_current_brake(std::uint8_t controller_id, float amps, Rounding r, const Limits& lim) {
  const float max = lim.max_abs_current_a;
  return encode(controller_id, amps, {PacketId::SetCurrentBrake, 1e3, Multiply::Double, 0.0f, max}, r);
}

CanResult set_rpm(std::uint8_t controller_id, float erpm, Rounding r, const Limits& lim) {
  const float max = lim.max_abs_erpm;
  return encode(controller_id, erpm, {PacketId::SetRpm, 1.0, Multiply::Double, -max, max}, r);
}

CanResult set_pos(std::uint8_t controller_id, float degrees, Rounding r) {
  return encode(controller_id, degrees, {PacketId::SetPos, 1e6, Multiply::Double, 0.0f, 360.0f, true}, r);
}

CanResult set_current_rel(std::uint8_t controller_id, float rel, float off_delay_s, Rounding r) {
  if (!std::isfinite(off_delay_s)) return CanResult::fail(VescError::NotFinite);
  CanResult f = encode(controller_id, rel, {PacketId::SetCurrentRel, 1e5, Multiply::Float, -1.0f, 1.0f}, r);
  if (!f || off_delay_s < 0.0f) return f;
  const auto delay = scale(off_delay_s, 1e3, Multiply::Float, r);
  if (!delay || delay.value() > 32767) return CanResult::fail(VescError::OutOfRange);
  put_i16_be(f.value().data + 4, static_cast<std::int16_t>(delay.value()));
  f.value().dlc = 6;
  return f;
}

CanResult set_current_brake_rel(std::uint8_t controller_id, float rel, Rounding r) {
  return encode(controller_id, rel, {PacketId::SetCurrentBrakeRel, 1e5, Multiply::Float, 0.0f, 1.0f}, r);
}

CanResult set_current_handbrake(std::uint8_t controller_id, float amps, Rounding r, const Limits& lim) {
  const float max = lim.max_abs_current_a;
  return encode(controller_id, amps, {PacketId::SetCurrentHandbrake, 1e3, Multiply::Float, 0.0f, max}, r);
}

Result<StatusFrame, VescError> decode_status(const port::CanFrame& frame) {
  using R = Result<StatusFrame, VescError>;
  if (!frame.extended || frame.id > port::CanFrame::kMaxExtendedId) return R::fail(VescError::NotVesc);
  std::uint8_t index = 0;
  const StatusLayout* layout = find_status(frame.id >> 8, index);
  if (layout == nullptr) return R::fail(VescError::NotVesc);
  if (frame.dlc != 8) return R::fail(VescError::BadLength);
  StatusFrame s;
  s.controller_id = static_cast<std::uint8_t>(frame.id & 0xFFu);
  s.packet = layout->packet;
  for (std::uint8_t i = 0; i < layout->count; ++i) {
    const StatusField& f = layout->fields[i];
    const std::uint8_t* d = frame.data + f.offset;
    const std::int32_t raw = f.wide ? get_i32_be(d) : std::int32_t{get_i16_be(d)};
    if (f.integer != nullptr) {
      s.*f.integer = raw;
    } else {
      s.*f.real = static_cast<float>(raw) / f.divisor;
    }
  }
  return R::ok(s);
}

bool Telemetry::update(const port::CanFrame& frame, std::uint8_t controller_id) {
  const auto r = decode_status(frame);
  if (!r || r.value().controller_id != controller_id) return false;
  const StatusFrame& s = r.value();
  std::uint8_t index = 0;
  copy_fields(*find_status(static_cast<std::uint32_t>(s.packet), index), s, latest);
  seen_mask = static_cast<std::uint8_t>(seen_mask | (1u << index));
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
