// VESC native CAN protocol (vedderb/bldc FW 7.x, CAN_MODE_VESC): setpoint commands, status
// decoding, and the UART packet framing. Extended id = (packet id << 8) | controller id,
// big-endian payloads, no CRC on CAN.
//
// Rounding policy (explicit, tested): a command value v with scale s goes on the wire as the
// integer nearest to v * s computed in double, ties away from zero (Rounding::Nearest, the
// default: -3.3 A -> -3300 mA). Rounding::TowardZeroLikeFirmware reproduces the firmware's
// own sender bit for bit (a C cast after the same multiply it uses: -3.3 A -> -3299 mA).
// Values outside the command's range or the int32 wire range are refused, never clamped
// silently; NaN and Inf are refused.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/result.hpp"

namespace cella::drivers::vesc {

enum class PacketId : std::uint8_t {
  SetDuty = 0,
  SetCurrent = 1,
  SetCurrentBrake = 2,
  SetRpm = 3,
  SetPos = 4,
  Status1 = 9,
  SetCurrentRel = 10,
  SetCurrentBrakeRel = 11,
  SetCurrentHandbrake = 12,
  SetCurrentHandbrakeRel = 13,
  Status2 = 14,
  Status3 = 15,
  Status4 = 16,
  Status5 = 27,
  Status6 = 58,
};

/// Commands to this id reach every VESC on the bus (comm_can.c decode_msg: id == 255).
constexpr std::uint8_t kBroadcastId = 255;

/// Whether a VESC can have `id` as its own controller id: app_configuration.controller_id is
/// a uint8_t (datatypes.h) and 255 is the broadcast id, so 0..254. An unconfigured VESC takes
/// an id from its UUID (hw.c hw_id_from_uuid: crc32c & 0x7F, skipping 1, 2, 3, 4, 10, 11),
/// so the id to use is the one VESC Tool shows (App Settings > General > VESC ID). O(1).
constexpr bool valid_controller_id(std::uint8_t id) {
  return id != kBroadcastId;
}

enum class Rounding : std::uint8_t { Nearest, TowardZeroLikeFirmware };

enum class VescError : std::uint8_t {
  None,
  NotFinite,   ///< NaN or Inf
  OutOfRange,  ///< outside the command's physical range or the wire's integer range
  NotVesc,     ///< standard id, or dlc / packet id not a VESC status
  BadLength,
  BufferTooSmall,
};

/// Physical ranges accepted by the encoders (the firmware's own limits are looser or absent).
struct Limits {
  float max_abs_duty = 1.0f;
  float max_abs_current_a = 500.0f;
  float max_abs_erpm = 2.0e6f;
};

// Command encoders: one CAN frame each, dlc 4 (6 for current_rel with off-delay). O(1), pure.
// SET_CURRENT is only ever the 4-byte form: the firmware mis-parses its 6-byte form.
Result<port::CanFrame, VescError> set_duty(std::uint8_t controller_id, float duty,
                                           Rounding r = Rounding::Nearest, const Limits& lim = {});
Result<port::CanFrame, VescError> set_current(std::uint8_t controller_id, float amps,
                                              Rounding r = Rounding::Nearest, const Limits& lim = {});
/// Brake current is a magnitude: negative values are refused.
Result<port::CanFrame, VescError> set_current_brake(std::uint8_t controller_id, float amps,
                                                    Rounding r = Rounding::Nearest, const Limits& lim = {});
Result<port::CanFrame, VescError> set_rpm(std::uint8_t controller_id, float erpm,
                                          Rounding r = Rounding::Nearest, const Limits& lim = {});
/// Degrees in [0, 360).
Result<port::CanFrame, VescError> set_pos(std::uint8_t controller_id, float degrees,
                                          Rounding r = Rounding::Nearest);
/// rel in [-1, 1]; off_delay_s >= 0 adds the int16 off-delay (ms), parsed in order by the firmware.
Result<port::CanFrame, VescError> set_current_rel(std::uint8_t controller_id, float rel,
                                                  float off_delay_s = -1.0f, Rounding r = Rounding::Nearest);
Result<port::CanFrame, VescError> set_current_brake_rel(std::uint8_t controller_id, float rel,
                                                        Rounding r = Rounding::Nearest);
Result<port::CanFrame, VescError> set_current_handbrake(std::uint8_t controller_id, float amps,
                                                        Rounding r = Rounding::Nearest,
                                                        const Limits& lim = {});

/// One decoded status frame. Only the fields of `packet` are meaningful.
struct StatusFrame {
  std::uint8_t controller_id = 0;
  PacketId packet = PacketId::Status1;
  // STATUS 1
  float erpm = 0, current_a = 0, duty = 0;
  // STATUS 2, 3
  float amp_hours = 0, amp_hours_charged = 0, watt_hours = 0, watt_hours_charged = 0;
  // STATUS 4
  float temp_fet_c = 0, temp_motor_c = 0, current_in_a = 0, pid_pos_deg = 0;
  // STATUS 5
  std::int32_t tachometer = 0;
  float v_in_v = 0;
  // STATUS 6
  float adc1_v = 0, adc2_v = 0, adc3_v = 0, ppm = 0;
};

/// Decodes STATUS 1..6 from one frame (extended id, dlc 8). O(1), pure.
Result<StatusFrame, VescError> decode_status(const port::CanFrame& frame);

/// The latest status of one controller, merged from the six frames. O(1) per frame.
struct Telemetry {
  StatusFrame latest;          ///< fields of every status kind seen so far
  std::uint8_t seen_mask = 0;  ///< bit k-1 set once STATUS k arrived
  std::uint32_t frames = 0;
  /// Merges `frame` when it is a status of `controller_id`; false otherwise (left intact).
  bool update(const port::CanFrame& frame, std::uint8_t controller_id);
};

/// Whether a VESC's status stream is arriving. The firmware sends no STATUS frame until the
/// user selects some (appconf_default.h: APPCONF_CAN_STATUS_MSGS_R1 = R2 = 0, at rates
/// APPCONF_CAN_STATUS_RATE_1 = 50 Hz and _2 = 5 Hz once selected), and only in CAN_MODE_VESC,
/// so silence is reported, never assumed away. timeout_us = 0 expects nothing (never missing).
/// Every call O(1).
class StatusWatch {
 public:
  StatusWatch(port::Micros timeout_us, port::Micros start_us)
      : timeout_us_(timeout_us), since_us_(start_us) {}
  /// A STATUS frame of the watched controller arrived at `now`; clears missing().
  void on_frame(port::Micros now) {
    since_us_ = now;
    ++frames_;
    missing_ = false;
  }
  /// Re-evaluates at `now`: missing() once no frame came for longer than the timeout (counted
  /// from the start when none ever came). Returns missing().
  bool update(port::Micros now) {
    const bool silent = timeout_us_ != 0 && now - since_us_ > timeout_us_;
    if (silent && !missing_) ++lapses_;
    missing_ = silent;
    return missing_;
  }
  [[nodiscard]] bool missing() const { return missing_; }
  /// Time since the last frame (since the start when none came). Wraps never: now >= start.
  [[nodiscard]] port::Micros silence_us(port::Micros now) const { return now - since_us_; }
  [[nodiscard]] std::uint32_t frames() const { return frames_; }
  /// How many times the stream went missing (each false -> true change).
  [[nodiscard]] std::uint32_t lapses() const { return lapses_; }
  [[nodiscard]] port::Micros timeout_us() const { return timeout_us_; }

 private:
  port::Micros timeout_us_;
  port::Micros since_us_;
  std::uint32_t frames_ = 0;
  std::uint32_t lapses_ = 0;
  bool missing_ = false;
};

/// VESC UART packet (comm/packet.c) for payloads of up to 255 bytes: 0x02, len, payload,
/// CRC-16/XMODEM big-endian, 0x03. Returns the packet length or 0 if cap is too small. O(n).
std::size_t uart_packet(const std::uint8_t* payload, std::size_t n, std::uint8_t* out, std::size_t cap);

}  // namespace cella::drivers::vesc
