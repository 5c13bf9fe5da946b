// The MAVLink 2 messages cella speaks, with their wire layouts (fields sorted by type size,
// extensions last in XML order) and CRC_EXTRA. Units and frames are MAVLink's own (NED, FRD):
// conversion to ENU happens in offboard_link, nowhere else. Every pack/unpack is O(max_len).
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink.hpp"

namespace cella::drivers::mavlink {

// MAV_CMD, MAV_RESULT, MAV_MODE_FLAG, MAV_FRAME values used by the driver.
constexpr std::uint16_t kCmdDoSetMode = 176;
constexpr std::uint16_t kCmdComponentArmDisarm = 400;
constexpr std::uint16_t kCmdSetMessageInterval = 511;
enum class MavResult : std::uint8_t {
  Accepted = 0,
  TemporarilyRejected = 1,
  Denied = 2,
  Unsupported = 3,
  Failed = 4,
  InProgress = 5,
  Cancelled = 6,
};
constexpr std::uint8_t kModeFlagCustomModeEnabled = 0x01;
constexpr std::uint8_t kModeFlagSafetyArmed = 0x80;
constexpr std::uint8_t kFrameLocalNed = 1;
constexpr std::uint8_t kFrameBodyNed = 8;
constexpr std::uint8_t kMavTypeGcs = 6;
constexpr std::uint8_t kMavTypeOnboardController = 18;
constexpr std::uint8_t kMavAutopilotInvalid = 8;
constexpr std::uint8_t kMavStateActive = 4;

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr std::uint8_t kMaxLen = 9;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = 3;
  void pack(std::uint8_t* p) const;
  static Heartbeat unpack(const std::uint8_t* p);
};

struct SetMode {
  static constexpr std::uint32_t kId = 11;
  static constexpr std::uint8_t kCrcExtra = 89;
  static constexpr std::uint8_t kMaxLen = 6;
  std::uint32_t custom_mode = 0;
  std::uint8_t target_system = 0;
  std::uint8_t base_mode = 0;
  void pack(std::uint8_t* p) const;
  static SetMode unpack(const std::uint8_t* p);
};

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr std::uint8_t kMaxLen = 28;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  void pack(std::uint8_t* p) const;
  static LocalPositionNed unpack(const std::uint8_t* p);
};

struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  static constexpr std::uint8_t kCrcExtra = 152;
  static constexpr std::uint8_t kMaxLen = 33;
  float param[7] = {};
  std::uint16_t command = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;
  void pack(std::uint8_t* p) const;
  static CommandLong unpack(const std::uint8_t* p);
};

struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::uint8_t kMaxLen = 10;
  std::uint16_t command = 0;
  std::uint8_t result = 0;
  std::uint8_t progress = 0;          // extension
  std::int32_t result_param2 = 0;     // extension
  std::uint8_t target_system = 0;     // extension
  std::uint8_t target_component = 0;  // extension
  void pack(std::uint8_t* p) const;
  static CommandAck unpack(const std::uint8_t* p);
};

/// Fields shared by SET_POSITION_TARGET_LOCAL_NED (84) and POSITION_TARGET_LOCAL_NED (85).
struct PositionTargetFields {
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t coordinate_frame = kFrameLocalNed;
};

struct SetPositionTargetLocalNed : PositionTargetFields {
  static constexpr std::uint32_t kId = 84;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::uint8_t kMaxLen = 53;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  void pack(std::uint8_t* p) const;
  static SetPositionTargetLocalNed unpack(const std::uint8_t* p);
};

struct PositionTargetLocalNed : PositionTargetFields {
  static constexpr std::uint32_t kId = 85;
  static constexpr std::uint8_t kCrcExtra = 140;
  static constexpr std::uint8_t kMaxLen = 51;
  void pack(std::uint8_t* p) const;
  static PositionTargetLocalNed unpack(const std::uint8_t* p);
};

struct ObstacleDistance {
  static constexpr std::uint32_t kId = 330;
  static constexpr std::uint8_t kCrcExtra = 23;
  static constexpr std::uint8_t kMaxLen = 167;
  static constexpr std::size_t kSectors = 72;
  std::uint64_t time_usec = 0;
  std::uint16_t distances[kSectors] = {};  ///< cm; UINT16_MAX unknown, max_distance+1 free
  std::uint16_t min_distance = 0;
  std::uint16_t max_distance = 0;
  std::uint8_t sensor_type = 0;
  std::uint8_t increment = 0;
  float increment_f = 0;   // extension
  float angle_offset = 0;  // extension
  std::uint8_t frame = 0;  // extension
  void pack(std::uint8_t* p) const;
  static ObstacleDistance unpack(const std::uint8_t* p);
};

struct Odometry {
  static constexpr std::uint32_t kId = 331;
  static constexpr std::uint8_t kCrcExtra = 91;
  static constexpr std::uint8_t kMaxLen = 233;
  std::uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;
  float q[4] = {1, 0, 0, 0};  ///< w, x, y, z: body (child frame) to frame_id
  float vx = 0, vy = 0, vz = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  float pose_covariance[21] = {};
  float velocity_covariance[21] = {};
  std::uint8_t frame_id = 0;
  std::uint8_t child_frame_id = 0;
  std::uint8_t reset_counter = 0;   // extension
  std::uint8_t estimator_type = 0;  // extension
  std::int8_t quality = 0;          // extension
  void pack(std::uint8_t* p) const;
  static Odometry unpack(const std::uint8_t* p);
};

/// Encodes message `m` into one frame in `out`, signed when `signing` is given (encode_frame).
/// Returns the frame length, 0 if cap is too small. O(M::kMaxLen) (+ one SHA-256 when signed).
template <class M>
std::size_t encode_message(const FrameHeader& header, const M& m, std::uint8_t* out, std::size_t cap,
                           const SigningContext* signing = nullptr) {
  std::uint8_t payload[M::kMaxLen] = {};
  m.pack(payload);
  return encode_frame(header, M::kId, payload, M::kMaxLen, out, cap, signing);
}

/// Decodes `frame` as M when it carries M's id; false otherwise (nothing written). O(M::kMaxLen).
template <class M>
bool decode_message(const Frame& frame, M& out) {
  if (frame.msgid != M::kId || !frame.crc_checked) return false;
  out = M::unpack(frame.payload);
  return true;
}

}  // namespace cella::drivers::mavlink
