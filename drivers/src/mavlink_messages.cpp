#include "cella/drivers/mavlink_messages.hpp"

#include "cella/drivers/byte_order.hpp"

namespace cella::drivers::mavlink {

namespace {
template <class M>
constexpr MessageInfo info_of() {
  return MessageInfo{M::kId, M::kCrcExtra, M::kMaxLen};
}
constexpr MessageInfo kMessages[] = {
    info_of<Heartbeat>(),
    info_of<SetMode>(),
    info_of<LocalPositionNed>(),
    info_of<CommandLong>(),
    info_of<CommandAck>(),
    info_of<SetPositionTargetLocalNed>(),
    info_of<PositionTargetLocalNed>(),
    info_of<ObstacleDistance>(),
    info_of<Odometry>(),
};

void pack_floats(std::uint8_t* p, const float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) put_f32_le(p + 4 * i, v[i]);
}
void unpack_floats(const std::uint8_t* p, float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) v[i] = get_f32_le(p + 4 * i);
}

// Offsets 4..47 of messages 84/85: x .. yaw_rate.
void pack_target(std::uint8_t* p, const PositionTargetFields& t) {
  put_u32_le(p, t.time_boot_ms);
  const float v[11] = {t.x, t.y, t.z, t.vx, t.vy, t.vz, t.afx, t.afy, t.afz, t.yaw, t.yaw_rate};
  pack_floats(p + 4, v, 11);
  put_u16_le(p + 48, t.type_mask);
}
void unpack_target(const std::uint8_t* p, PositionTargetFields& t) {
  t.time_boot_ms = get_u32_le(p);
  float v[11];
  unpack_floats(p + 4, v, 11);
  t.x = v[0], t.y = v[1], t.z = v[2], t.vx = v[3], t.vy = v[4], t.vz = v[5];
  t.afx = v[6], t.afy = v[7], t.afz = v[8], t.yaw = v[9], t.yaw_rate = v[10];
  t.type_mask = get_u16_le(p + 48);
}
}  // namespace

const MessageInfo* find_message_info(std::uint32_t msgid) {
  for (const MessageInfo& m : kMessages) {
    if (m.msgid == msgid) return &m;
  }
  return nullptr;
}

void Heartbeat::pack(std::uint8_t* p) const {
  put_u32_le(p, custom_mode);
  p[4] = type, p[5] = autopilot, p[6] = base_mode, p[7] = system_status, p[8] = mavlink_version;
}
Heartbeat Heartbeat::unpack(const std::uint8_t* p) {
  Heartbeat m;
  m.custom_mode = get_u32_le(p);
  m.type = p[4], m.autopilot = p[5], m.base_mode = p[6], m.system_status = p[7], m.mavlink_version = p[8];
  return m;
}

void SetMode::pack(std::uint8_t* p) const {
  put_u32_le(p, custom_mode);
  p[4] = target_system, p[5] = base_mode;
}
SetMode SetMode::unpack(const std::uint8_t* p) {
  SetMode m;
  m.custom_mode = get_u32_le(p);
  m.target_system = p[4], m.base_mode = p[5];
  return m;
}

void LocalPositionNed::pack(std::uint8_t* p) const {
  put_u32_le(p, time_boot_ms);
  const float v[6] = {x, y, z, vx, vy, vz};
  pack_floats(p + 4, v, 6);
}
LocalPositionNed LocalPositionNed::unpack(const std::uint8_t* p) {
  LocalPositionNed m;
  m.time_boot_ms = get_u32_le(p);
  float v[6];
  unpack_floats(p + 4, v, 6);
  m.x = v[0], m.y = v[1], m.z = v[2], m.vx = v[3], m.vy = v[4], m.vz = v[5];
  return m;
}

void CommandLong::pack(std::uint8_t* p) const {
  pack_floats(p, param, 7);
  put_u16_le(p + 28, command);
  p[30] = target_system, p[31] = target_component, p[32] = confirmation;
}
CommandLong CommandLong::unpack(const std::uint8_t* p) {
  CommandLong m;
  unpack_floats(p, m.param, 7);
  m.command = get_u16_le(p + 28);
  m.target_system = p[30], m.target_component = p[31], m.confirmation = p[32];
  return m;
}

void CommandAck::pack(std::uint8_t* p) const {
  put_u16_le(p, command);
  p[2] = result, p[3] = progress;
  put_u32_le(p + 4, static_cast<std::uint32_t>(result_param2));
  p[8] = target_system, p[9] = target_component;
}
CommandAck CommandAck::unpack(const std::uint8_t* p) {
  CommandAck m;
  m.command = get_u16_le(p);
  m.result = p[2], m.progress = p[3];
  m.result_param2 = static_cast<std::int32_t>(get_u32_le(p + 4));
  m.target_system = p[8], m.target_component = p[9];
  return m;
}

void SetPositionTargetLocalNed::pack(std::uint8_t* p) const {
  pack_target(p, *this);
  p[50] = target_system, p[51] = target_component, p[52] = coordinate_frame;
}
SetPositionTargetLocalNed SetPositionTargetLocalNed::unpack(const std::uint8_t* p) {
  SetPositionTargetLocalNed m;
  unpack_target(p, m);
  m.target_system = p[50], m.target_component = p[51], m.coordinate_frame = p[52];
  return m;
}

void PositionTargetLocalNed::pack(std::uint8_t* p) const {
  pack_target(p, *this);
  p[50] = coordinate_frame;
}
PositionTargetLocalNed PositionTargetLocalNed::unpack(const std::uint8_t* p) {
  PositionTargetLocalNed m;
  unpack_target(p, m);
  m.coordinate_frame = p[50];
  return m;
}

void ObstacleDistance::pack(std::uint8_t* p) const {
  put_u64_le(p, time_usec);
  for (std::size_t i = 0; i < kSectors; ++i) put_u16_le(p + 8 + 2 * i, distances[i]);
  put_u16_le(p + 152, min_distance);
  put_u16_le(p + 154, max_distance);
  p[156] = sensor_type, p[157] = increment;
  put_f32_le(p + 158, increment_f);
  put_f32_le(p + 162, angle_offset);
  p[166] = frame;
}
ObstacleDistance ObstacleDistance::unpack(const std::uint8_t* p) {
  ObstacleDistance m;
  m.time_usec = get_u64_le(p);
  for (std::size_t i = 0; i < kSectors; ++i) m.distances[i] = get_u16_le(p + 8 + 2 * i);
  m.min_distance = get_u16_le(p + 152);
  m.max_distance = get_u16_le(p + 154);
  m.sensor_type = p[156], m.increment = p[157];
  m.increment_f = get_f32_le(p + 158);
  m.angle_offset = get_f32_le(p + 162);
  m.frame = p[166];
  return m;
}

void Odometry::pack(std::uint8_t* p) const {
  put_u64_le(p, time_usec);
  const float a[3] = {x, y, z};
  pack_floats(p + 8, a, 3);
  pack_floats(p + 20, q, 4);
  const float b[6] = {vx, vy, vz, rollspeed, pitchspeed, yawspeed};
  pack_floats(p + 36, b, 6);
  pack_floats(p + 60, pose_covariance, 21);
  pack_floats(p + 144, velocity_covariance, 21);
  p[228] = frame_id, p[229] = child_frame_id, p[230] = reset_counter, p[231] = estimator_type;
  p[232] = static_cast<std::uint8_t>(quality);
}
Odometry Odometry::unpack(const std::uint8_t* p) {
  Odometry m;
  m.time_usec = get_u64_le(p);
  float a[3], b[6];
  unpack_floats(p + 8, a, 3);
  unpack_floats(p + 20, m.q, 4);
  unpack_floats(p + 36, b, 6);
  m.x = a[0], m.y = a[1], m.z = a[2];
  m.vx = b[0], m.vy = b[1], m.vz = b[2], m.rollspeed = b[3], m.pitchspeed = b[4], m.yawspeed = b[5];
  unpack_floats(p + 60, m.pose_covariance, 21);
  unpack_floats(p + 144, m.velocity_covariance, 21);
  m.frame_id = p[228], m.child_frame_id = p[229], m.reset_counter = p[230], m.estimator_type = p[231];
  m.quality = static_cast<std::int8_t>(p[232]);
  return m;
}

}  // namespace cella::drivers::mavlink
