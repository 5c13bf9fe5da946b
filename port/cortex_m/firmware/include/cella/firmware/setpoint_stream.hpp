// The firmware's output: each UAV setpoint as one MAVLink 2 SET_POSITION_TARGET_LOCAL_NED
// frame (position + velocity feed-forward + yaw; acceleration and yaw rate ignored), plus a
// HEARTBEAT, encoded with the project's driver (drivers/mavlink). ENU becomes NED here, through
// drivers/ned_enu, nowhere else.
//
// SetpointHash is the cross-target fingerprint of a run: FNV-1a over the bits of every
// setpoint message's x, y, z, vx, vy, vz and yaw, in order. The firmware computes it from the
// messages it sends; the host check computes it again from the frames it decodes off the wire
// and from its own native run of the same scenario. No heap; every call is O(frame length).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/ned_enu.hpp"
#include "cella/navigator.hpp"

namespace cella::firmware {

/// POSITION_TARGET_TYPEMASK: ignore acceleration (bits 7-9) and yaw rate (bit 12).
inline constexpr std::uint16_t kPositionVelocityYawMask = 0x01C0u | 0x0800u;

/// The message for one setpoint at `time_ms`. O(1).
inline drivers::mavlink::SetPositionTargetLocalNed to_message(const UavSetpoint& sp, std::uint32_t time_ms,
                                                              std::uint8_t target_system,
                                                              std::uint8_t target_component) {
  drivers::mavlink::SetPositionTargetLocalNed m;
  m.time_boot_ms = time_ms;
  m.target_system = target_system;
  m.target_component = target_component;
  m.coordinate_frame = drivers::mavlink::kFrameLocalNed;
  m.type_mask = kPositionVelocityYawMask;
  const Vec3 p = drivers::enu_to_ned(sp.position);
  const Vec3 v = drivers::enu_to_ned(sp.velocity);
  m.x = p.x(), m.y = p.y(), m.z = p.z();
  m.vx = v.x(), m.vy = v.y(), m.vz = v.z();
  m.yaw = drivers::yaw_enu_to_ned(sp.yaw);
  return m;
}

/// FNV-1a over the bits of the setpoint fields of a message sequence.
class SetpointHash {
 public:
  void add(const drivers::mavlink::PositionTargetFields& m) {
    const float f[7] = {m.x, m.y, m.z, m.vx, m.vy, m.vz, m.yaw};
    for (float x : f) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &x, sizeof bits);
      for (int i = 0; i < 4; ++i) {
        h_ ^= (bits >> (8 * i)) & 0xFFu;
        h_ *= 16777619u;
      }
    }
    ++count_;
  }
  [[nodiscard]] std::uint32_t value() const { return h_; }
  [[nodiscard]] std::uint32_t count() const { return count_; }

 private:
  std::uint32_t h_ = 2166136261u;
  std::uint32_t count_ = 0;
};

/// Encodes the firmware's frames with one sequence counter.
class SetpointStream {
 public:
  static constexpr std::size_t kMaxFrame = drivers::mavlink::kMaxFrameLen;

  explicit SetpointStream(std::uint8_t sysid = 1, std::uint8_t compid = 191, std::uint8_t target_system = 1,
                          std::uint8_t target_component = 1)
      : target_system_(target_system), target_component_(target_component) {
    header_.sysid = sysid;
    header_.compid = compid;
  }

  /// One SET_POSITION_TARGET_LOCAL_NED for `sp` into out (kMaxFrame bytes suffice); adds it to
  /// hash(). Returns the frame length (0 if cap is too small: nothing counted). O(frame).
  std::size_t encode_setpoint(const UavSetpoint& sp, std::uint32_t time_ms, std::uint8_t* out,
                              std::size_t cap) {
    const auto m = to_message(sp, time_ms, target_system_, target_component_);
    const std::size_t n = encode(m, out, cap);
    if (n > 0) hash_.add(m);
    return n;
  }

  /// One HEARTBEAT (onboard controller, active). O(frame).
  std::size_t encode_heartbeat(std::uint8_t* out, std::size_t cap) {
    drivers::mavlink::Heartbeat hb;
    hb.type = drivers::mavlink::kMavTypeOnboardController;
    hb.autopilot = drivers::mavlink::kMavAutopilotInvalid;
    hb.system_status = drivers::mavlink::kMavStateActive;
    return encode(hb, out, cap);
  }

  [[nodiscard]] const SetpointHash& hash() const { return hash_; }

 private:
  template <class M>
  std::size_t encode(const M& m, std::uint8_t* out, std::size_t cap) {
    header_.seq = seq_;
    const std::size_t n = drivers::mavlink::encode_message(header_, m, out, cap);
    if (n > 0) seq_ = static_cast<std::uint8_t>(seq_ + 1u);
    return n;
  }

  drivers::mavlink::FrameHeader header_{};
  std::uint8_t seq_ = 0;
  std::uint8_t target_system_;
  std::uint8_t target_component_;
  SetpointHash hash_;
};

}  // namespace cella::firmware
