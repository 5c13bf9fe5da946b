// The firmware's output: each UAV setpoint as one MAVLink 2 SET_POSITION_TARGET_LOCAL_NED
// frame (position + yaw with velocity and acceleration feed-forward, as cella_node sends), plus a
// HEARTBEAT, encoded with the project's driver (drivers/mavlink; ENU becomes NED in
// drivers::position_target_message, nowhere else).
//
// The stream's SetpointHash (drivers/setpoint_hash.hpp) is the cross-target fingerprint of a
// run: the host check computes it again from the frames it decodes off the wire and from its
// own native run of the same scenario. No heap; every call is O(frame length).
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/setpoint_hash.hpp"
#include "cella/drivers/vehicle_output.hpp"
#include "cella/navigator.hpp"

namespace cella::firmware {

/// The message for one setpoint at `time_ms`: the offboard link's encoding of the navigator's
/// setpoint (drivers/vehicle_output.hpp), so the firmware sends what cella_node sends. O(1).
inline drivers::mavlink::SetPositionTargetLocalNed to_message(const UavSetpoint& sp, std::uint32_t time_ms,
                                                              std::uint8_t target_system,
                                                              std::uint8_t target_component) {
  return drivers::position_target_message(drivers::uav_link_setpoint(sp), drivers::AutopilotProfile::Px4,
                                          time_ms, target_system, target_component);
}

/// The cross-target fingerprint (drivers/setpoint_hash.hpp).
using SetpointHash = drivers::SetpointHash;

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
