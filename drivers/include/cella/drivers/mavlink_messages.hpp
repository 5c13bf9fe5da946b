// The MAVLink 2 messages cella speaks, with their wire layouts (fields sorted by type size,
// extensions last in XML order) and CRC_EXTRA. Units and frames are MAVLink's own (NED, FRD):
// conversion to ENU happens in offboard_link, nowhere else.
//
// Each message lists its fields once, in wire order, in `fields(m, f)`: one call
// f(field, ...) per run of fields. pack_message / unpack_message walk that list with a byte
// cursor (little-endian, arrays element by element), and wire_size<M>() checks it against
// kMaxLen at compile time, so a message's layout is written down in exactly one place.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/byte_order.hpp"
#include "cella/drivers/mavlink.hpp"

namespace cella::drivers::mavlink {

// MAV_CMD, MAV_RESULT, MAV_MODE_FLAG, MAV_FRAME values used by the driver.
constexpr std::uint16_t kCmdNavReturnToLaunch = 20;
constexpr std::uint16_t kCmdNavLand = 21;
constexpr std::uint16_t kCmdNavWaypoint = 16;
constexpr std::uint16_t kCmdNavTakeoff = 22;
constexpr std::uint16_t kCmdDoSetMode = 176;
constexpr std::uint16_t kCmdDoReposition = 192;
constexpr std::uint16_t kCmdComponentArmDisarm = 400;
constexpr std::uint16_t kCmdSetMessageInterval = 511;
constexpr std::uint16_t kCmdRequestMessage = 512;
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
constexpr std::uint8_t kFrameGlobal = 0;             ///< lat/lon (degE7 in *_INT), altitude AMSL
constexpr std::uint8_t kFrameGlobalRelativeAlt = 3;  ///< altitude above home
constexpr std::uint8_t kFrameLocalEnu = 4;
constexpr std::uint8_t kFrameGlobalInt = 5;
constexpr std::uint8_t kFrameGlobalRelativeAltInt = 6;
constexpr std::uint8_t kMissionTypeMission = 0;
/// MAV_MISSION_RESULT values used by the mission client.
enum class MissionResult : std::uint8_t {
  Accepted = 0,
  Error = 1,
  UnsupportedFrame = 2,
  Unsupported = 3,
  NoSpace = 4,
  Invalid = 5,
  InvalidSequence = 13,
  Denied = 14,
  OperationCancelled = 15,
};
/// MISSION_STATE (MISSION_CURRENT.mission_state).
constexpr std::uint8_t kMissionStateNoMission = 1;
constexpr std::uint8_t kMissionStateActive = 3;
constexpr std::uint8_t kMissionStateComplete = 5;
constexpr std::uint8_t kMavTypeGcs = 6;
constexpr std::uint8_t kMavTypeOnboardController = 18;
constexpr std::uint8_t kMavTypeGroundRover = 10;
constexpr std::uint8_t kMavTypeSurfaceBoat = 11;
constexpr std::uint8_t kMavAutopilotArdupilotmega = 3;  ///< every ArduPilot vehicle
constexpr std::uint8_t kMavAutopilotInvalid = 8;
constexpr std::uint8_t kMavAutopilotPx4 = 12;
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
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.custom_mode, m.type, m.autopilot, m.base_mode, m.system_status, m.mavlink_version);
  }
};

struct SetMode {
  static constexpr std::uint32_t kId = 11;
  static constexpr std::uint8_t kCrcExtra = 89;
  static constexpr std::uint8_t kMaxLen = 6;
  std::uint32_t custom_mode = 0;
  std::uint8_t target_system = 0;
  std::uint8_t base_mode = 0;
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.custom_mode, m.target_system, m.base_mode);
  }
};

struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::uint8_t kMaxLen = 28;
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;                 ///< rad, body FRD to NED (Euler 3-2-1)
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< rad/s
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.time_boot_ms, m.roll, m.pitch, m.yaw, m.rollspeed, m.pitchspeed, m.yawspeed);
  }
};

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr std::uint8_t kMaxLen = 28;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.time_boot_ms, m.x, m.y, m.z, m.vx, m.vy, m.vz);
  }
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
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.param, m.command, m.target_system, m.target_component, m.confirmation);
  }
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
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.command, m.result, m.progress, m.result_param2, m.target_system, m.target_component);
  }
};

/// TIMESYNC: tc1 == 0 asks the receiver to answer with tc1 = its time (ns) and ts1 echoed.
struct Timesync {
  static constexpr std::uint32_t kId = 111;
  static constexpr std::uint8_t kCrcExtra = 34;
  static constexpr std::uint8_t kMaxLen = 18;
  std::int64_t tc1 = 0;               ///< ns
  std::int64_t ts1 = 0;               ///< ns
  std::uint8_t target_system = 0;     // extension
  std::uint8_t target_component = 0;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.tc1, m.ts1, m.target_system, m.target_component);
  }
};

/// STATUSTEXT: the autopilot's words. `text` is not NUL-terminated when all 50 bytes are used.
struct Statustext {
  static constexpr std::uint32_t kId = 253;
  static constexpr std::uint8_t kCrcExtra = 83;
  static constexpr std::uint8_t kMaxLen = 54;
  static constexpr std::size_t kTextLen = 50;
  std::uint8_t severity = 0;  ///< MAV_SEVERITY: 0 emergency .. 7 debug
  char text[kTextLen] = {};
  std::uint16_t id = 0;        // extension: non-zero when the text spans several chunks
  std::uint8_t chunk_seq = 0;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.severity, m.text, m.id, m.chunk_seq);
  }
};

/// Fields shared by SET_POSITION_TARGET_LOCAL_NED (84) and POSITION_TARGET_LOCAL_NED (85).
struct PositionTargetFields {
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t coordinate_frame = kFrameLocalNed;
  /// time_boot_ms .. type_mask (offsets 0..49); coordinate_frame comes after the target ids.
  template <class Self, class F>
  static constexpr void target_fields(Self& m, F& f) {
    f(m.time_boot_ms, m.x, m.y, m.z, m.vx, m.vy, m.vz, m.afx, m.afy, m.afz, m.yaw, m.yaw_rate, m.type_mask);
  }
};

struct SetPositionTargetLocalNed : PositionTargetFields {
  static constexpr std::uint32_t kId = 84;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::uint8_t kMaxLen = 53;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    target_fields(m, f);
    f(m.target_system, m.target_component, m.coordinate_frame);
  }
};

struct PositionTargetLocalNed : PositionTargetFields {
  static constexpr std::uint32_t kId = 85;
  static constexpr std::uint8_t kCrcExtra = 140;
  static constexpr std::uint8_t kMaxLen = 51;
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    target_fields(m, f);
    f(m.coordinate_frame);
  }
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
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.time_usec, m.distances, m.min_distance, m.max_distance, m.sensor_type, m.increment);
    f(m.increment_f, m.angle_offset, m.frame);
  }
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
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.time_usec, m.x, m.y, m.z, m.q, m.vx, m.vy, m.vz, m.rollspeed, m.pitchspeed, m.yawspeed);
    f(m.pose_covariance, m.velocity_covariance, m.frame_id, m.child_frame_id, m.reset_counter);
    f(m.estimator_type, m.quality);
  }
};

// The mission protocol (mavlink.io "Mission Protocol"): a download is MISSION_REQUEST_LIST ->
// MISSION_COUNT, then MISSION_REQUEST_INT -> MISSION_ITEM_INT per item, then MISSION_ACK.
struct MissionCurrent {
  static constexpr std::uint32_t kId = 42;
  static constexpr std::uint8_t kCrcExtra = 28;
  static constexpr std::uint8_t kMaxLen = 18;
  std::uint16_t seq = 0;
  std::uint16_t total = 0;            // extension; UINT16_MAX: no mission
  std::uint8_t mission_state = 0;     // extension: MISSION_STATE
  std::uint8_t mission_mode = 0;      // extension: 1 when executing the mission
  std::uint32_t mission_id = 0;       // extension
  std::uint32_t fence_id = 0;         // extension
  std::uint32_t rally_points_id = 0;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.seq, m.total, m.mission_state, m.mission_mode, m.mission_id, m.fence_id, m.rally_points_id);
  }
};

struct MissionRequestList {
  static constexpr std::uint32_t kId = 43;
  static constexpr std::uint8_t kCrcExtra = 132;
  static constexpr std::uint8_t kMaxLen = 3;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t mission_type = kMissionTypeMission;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.target_system, m.target_component, m.mission_type);
  }
};

struct MissionCount {
  static constexpr std::uint32_t kId = 44;
  static constexpr std::uint8_t kCrcExtra = 221;
  static constexpr std::uint8_t kMaxLen = 9;
  std::uint16_t count = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t mission_type = kMissionTypeMission;  // extension
  std::uint32_t opaque_id = 0;                      // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.count, m.target_system, m.target_component, m.mission_type, m.opaque_id);
  }
};

struct MissionItemReached {
  static constexpr std::uint32_t kId = 46;
  static constexpr std::uint8_t kCrcExtra = 11;
  static constexpr std::uint8_t kMaxLen = 2;
  std::uint16_t seq = 0;
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.seq);
  }
};

struct MissionAck {
  static constexpr std::uint32_t kId = 47;
  static constexpr std::uint8_t kCrcExtra = 153;
  static constexpr std::uint8_t kMaxLen = 8;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t type = 0;                            ///< MAV_MISSION_RESULT
  std::uint8_t mission_type = kMissionTypeMission;  // extension
  std::uint32_t opaque_id = 0;                      // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.target_system, m.target_component, m.type, m.mission_type, m.opaque_id);
  }
};

/// The local frame's origin (the EKF origin): what a global position is projected around.
struct GpsGlobalOrigin {
  static constexpr std::uint32_t kId = 49;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::uint8_t kMaxLen = 20;
  std::int32_t latitude = 0;    ///< degE7
  std::int32_t longitude = 0;   ///< degE7
  std::int32_t altitude = 0;    ///< mm, AMSL
  std::uint64_t time_usec = 0;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.latitude, m.longitude, m.altitude, m.time_usec);
  }
};

struct MissionRequestInt {
  static constexpr std::uint32_t kId = 51;
  static constexpr std::uint8_t kCrcExtra = 196;
  static constexpr std::uint8_t kMaxLen = 5;
  std::uint16_t seq = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t mission_type = kMissionTypeMission;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.seq, m.target_system, m.target_component, m.mission_type);
  }
};

/// A mission item. x, y: degE7 in global frames, metres * 1e4 in local ones; z: metres.
struct MissionItemInt {
  static constexpr std::uint32_t kId = 73;
  static constexpr std::uint8_t kCrcExtra = 38;
  static constexpr std::uint8_t kMaxLen = 38;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0;
  std::int32_t x = 0;
  std::int32_t y = 0;
  float z = 0;
  std::uint16_t seq = 0;
  std::uint16_t command = 0;  ///< MAV_CMD
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t frame = 0;  ///< MAV_FRAME
  std::uint8_t current = 0;
  std::uint8_t autocontinue = 1;
  std::uint8_t mission_type = kMissionTypeMission;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.param1, m.param2, m.param3, m.param4, m.x, m.y, m.z, m.seq, m.command);
    f(m.target_system, m.target_component, m.frame, m.current, m.autocontinue, m.mission_type);
  }
};

/// A command with a position: x, y as in MISSION_ITEM_INT.
struct CommandInt {
  static constexpr std::uint32_t kId = 75;
  static constexpr std::uint8_t kCrcExtra = 158;
  static constexpr std::uint8_t kMaxLen = 35;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0;
  std::int32_t x = 0;
  std::int32_t y = 0;
  float z = 0;
  std::uint16_t command = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t frame = 0;
  std::uint8_t current = 0;
  std::uint8_t autocontinue = 0;
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.param1, m.param2, m.param3, m.param4, m.x, m.y, m.z, m.command);
    f(m.target_system, m.target_component, m.frame, m.current, m.autocontinue);
  }
};

/// Home: where relative altitudes are measured from, also in the local frame (x, y, z NED).
struct HomePosition {
  static constexpr std::uint32_t kId = 242;
  static constexpr std::uint8_t kCrcExtra = 104;
  static constexpr std::uint8_t kMaxLen = 60;
  std::int32_t latitude = 0;   ///< degE7
  std::int32_t longitude = 0;  ///< degE7
  std::int32_t altitude = 0;   ///< mm, AMSL
  float x = 0, y = 0, z = 0;   ///< m, local NED
  float q[4] = {1, 0, 0, 0};
  float approach_x = 0, approach_y = 0, approach_z = 0;
  std::uint64_t time_usec = 0;  // extension
  template <class Self, class F>
  static constexpr void fields(Self& m, F& f) {
    f(m.latitude, m.longitude, m.altitude, m.x, m.y, m.z, m.q, m.approach_x, m.approach_y, m.approach_z);
    f(m.time_usec);
  }
};

namespace detail {
// Cursors for M::fields: each advances by the wire size of what it is given.
struct FieldSize {
  std::size_t n = 0;
  template <class... T>
  constexpr void operator()(const T&... v) {
    ((n += sizeof v), ...);
  }
};
struct FieldWriter {
  std::uint8_t* p;
  template <class... T>
  void operator()(const T&... v) {
    (put(v), ...);
  }
  void put(std::uint8_t v) { *p++ = v; }
  void put(std::int8_t v) { *p++ = static_cast<std::uint8_t>(v); }
  void put(char v) { *p++ = static_cast<std::uint8_t>(v); }
  void put(std::uint16_t v) { put_u16_le(p, v), p += 2; }
  void put(std::uint32_t v) { put_u32_le(p, v), p += 4; }
  void put(std::int32_t v) { put(static_cast<std::uint32_t>(v)); }
  void put(std::uint64_t v) { put_u64_le(p, v), p += 8; }
  void put(std::int64_t v) { put(static_cast<std::uint64_t>(v)); }
  void put(float v) { put_f32_le(p, v), p += 4; }
  template <class T, std::size_t N>
  void put(const T (&a)[N]) {
    for (const T& v : a) put(v);
  }
};
struct FieldReader {
  const std::uint8_t* p;
  template <class... T>
  void operator()(T&... v) {
    (get(v), ...);
  }
  void get(std::uint8_t& v) { v = *p++; }
  void get(std::int8_t& v) { v = static_cast<std::int8_t>(*p++); }
  void get(char& v) { v = static_cast<char>(*p++); }
  void get(std::uint16_t& v) { v = get_u16_le(p), p += 2; }
  void get(std::uint32_t& v) { v = get_u32_le(p), p += 4; }
  void get(std::int32_t& v) { v = static_cast<std::int32_t>(get_u32_le(p)), p += 4; }
  void get(std::uint64_t& v) { v = get_u64_le(p), p += 8; }
  void get(std::int64_t& v) { v = static_cast<std::int64_t>(get_u64_le(p)), p += 8; }
  void get(float& v) { v = get_f32_le(p), p += 4; }
  template <class T, std::size_t N>
  void get(T (&a)[N]) {
    for (T& v : a) get(v);
  }
};
}  // namespace detail

/// Bytes of M's fields on the wire. Compile time.
template <class M>
constexpr std::size_t wire_size() {
  M m{};
  detail::FieldSize s;
  M::fields(m, s);
  return s.n;
}

/// Writes m's fields in wire order to p[0..M::kMaxLen). O(M::kMaxLen), touches only p.
template <class M>
void pack_message(const M& m, std::uint8_t* p) {
  static_assert(wire_size<M>() == M::kMaxLen, "fields() does not match kMaxLen");
  detail::FieldWriter w{p};
  M::fields(m, w);
}

/// Reads M's fields in wire order from p[0..M::kMaxLen). O(M::kMaxLen), pure.
template <class M>
M unpack_message(const std::uint8_t* p) {
  static_assert(wire_size<M>() == M::kMaxLen, "fields() does not match kMaxLen");
  M m;
  detail::FieldReader r{p};
  M::fields(m, r);
  return m;
}

/// Encodes message `m` into one frame in `out`, signed when `signing` is given (encode_frame).
/// Returns the frame length, 0 if cap is too small. O(M::kMaxLen) (+ one SHA-256 when signed).
template <class M>
std::size_t encode_message(const FrameHeader& header, const M& m, std::uint8_t* out, std::size_t cap,
                           const SigningContext* signing = nullptr) {
  std::uint8_t payload[M::kMaxLen] = {};
  pack_message(m, payload);
  return encode_frame(header, M::kId, payload, M::kMaxLen, out, cap, signing);
}

/// Decodes `frame` as M when it carries M's id; false otherwise (nothing written). O(M::kMaxLen).
template <class M>
bool decode_message(const Frame& frame, M& out) {
  if (frame.msgid != M::kId || !frame.crc_checked) return false;
  out = unpack_message<M>(frame.payload);
  return true;
}

}  // namespace cella::drivers::mavlink
