// Every MAVLink 2 vector in shared/protocol-vectors/mavlink2.json: our encoder reproduces the
// frame byte for byte from the vector's field values, and our parser + decoders give the
// field values back (floats compared bit for bit, NaN as NaN).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "alloc_guard.hpp"
#include "cella/drivers/crc16.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "mini_json.hpp"

namespace {

using namespace cella::drivers::mavlink;
using cella::test::Json;

const Json& vectors() {
  static const Json j = cella::test::load_json(cella::test::vectors_dir() + "/mavlink2.json");
  return j;
}

void expect_same_float(float got, const Json& want, const std::string& what) {
  const float w = want.f32();
  if (std::isnan(w)) {
    EXPECT_TRUE(std::isnan(got)) << what;
  } else {
    std::uint32_t a, b;
    std::memcpy(&a, &got, 4);
    std::memcpy(&b, &w, 4);
    EXPECT_EQ(a, b) << what << " got " << got << " want " << w;
  }
}

template <class M>
void fill_target(M& m, const Json& f) {
  m.time_boot_ms = static_cast<std::uint32_t>(f["time_boot_ms"].u64());
  m.x = f["x"].f32(), m.y = f["y"].f32(), m.z = f["z"].f32();
  m.vx = f["vx"].f32(), m.vy = f["vy"].f32(), m.vz = f["vz"].f32();
  m.afx = f["afx"].f32(), m.afy = f["afy"].f32(), m.afz = f["afz"].f32();
  m.yaw = f["yaw"].f32(), m.yaw_rate = f["yaw_rate"].f32();
  m.type_mask = static_cast<std::uint16_t>(f["type_mask"].u64());
  m.coordinate_frame = static_cast<std::uint8_t>(f["coordinate_frame"].u64());
}
template <class M>
void check_target(const M& m, const Json& f) {
  EXPECT_EQ(m.time_boot_ms, f["time_boot_ms"].u64());
  for (const char* k : {"x", "y", "z", "vx", "vy", "vz", "afx", "afy", "afz", "yaw", "yaw_rate"}) {
    const float v = std::string(k) == "x"     ? m.x
                    : std::string(k) == "y"   ? m.y
                    : std::string(k) == "z"   ? m.z
                    : std::string(k) == "vx"  ? m.vx
                    : std::string(k) == "vy"  ? m.vy
                    : std::string(k) == "vz"  ? m.vz
                    : std::string(k) == "afx" ? m.afx
                    : std::string(k) == "afy" ? m.afy
                    : std::string(k) == "afz" ? m.afz
                    : std::string(k) == "yaw" ? m.yaw
                                              : m.yaw_rate;
    expect_same_float(v, f[k], k);
  }
  EXPECT_EQ(m.type_mask, f["type_mask"].u64());
  EXPECT_EQ(m.coordinate_frame, f["coordinate_frame"].u64());
}

std::uint8_t u8(const Json& j) {
  return static_cast<std::uint8_t>(j.u64());
}

// Builds the message from the vector's fields, encodes it, and returns the frame.
std::vector<std::uint8_t> encode_vector(const Json& v) {
  const Json& f = v["fields"];
  const Json& h = v["header"];
  FrameHeader hdr;
  hdr.seq = u8(h["seq"]), hdr.sysid = u8(h["sysid"]), hdr.compid = u8(h["compid"]);
  hdr.compat_flags = u8(h["compat_flags"]);
  std::uint8_t out[kMaxFrameLen];
  std::size_t n = 0;
  const std::string msg = v["message"].str();
  // Only the encoder runs under the allocation guard (the JSON look-ups allocate).
  auto encode = [&](const auto& m) {
    cella::test::AllocationGuard guard("mavlink encode");
    return encode_message(hdr, m, out, sizeof out);
  };
  if (msg == "HEARTBEAT") {
    Heartbeat m;
    m.type = u8(f["type"]), m.autopilot = u8(f["autopilot"]), m.base_mode = u8(f["base_mode"]);
    m.custom_mode = static_cast<std::uint32_t>(f["custom_mode"].u64());
    m.system_status = u8(f["system_status"]), m.mavlink_version = u8(f["mavlink_version"]);
    n = encode(m);
  } else if (msg == "SET_MODE") {
    SetMode m;
    m.target_system = u8(f["target_system"]), m.base_mode = u8(f["base_mode"]);
    m.custom_mode = static_cast<std::uint32_t>(f["custom_mode"].u64());
    n = encode(m);
  } else if (msg == "SET_POSITION_TARGET_LOCAL_NED") {
    SetPositionTargetLocalNed m;
    fill_target(m, f);
    m.target_system = u8(f["target_system"]), m.target_component = u8(f["target_component"]);
    n = encode(m);
  } else if (msg == "POSITION_TARGET_LOCAL_NED") {
    PositionTargetLocalNed m;
    fill_target(m, f);
    n = encode(m);
  } else if (msg == "LOCAL_POSITION_NED") {
    LocalPositionNed m;
    m.time_boot_ms = static_cast<std::uint32_t>(f["time_boot_ms"].u64());
    m.x = f["x"].f32(), m.y = f["y"].f32(), m.z = f["z"].f32();
    m.vx = f["vx"].f32(), m.vy = f["vy"].f32(), m.vz = f["vz"].f32();
    n = encode(m);
  } else if (msg == "ODOMETRY") {
    Odometry m;
    m.time_usec = f["time_usec"].u64();
    m.x = f["x"].f32(), m.y = f["y"].f32(), m.z = f["z"].f32();
    for (int i = 0; i < 4; ++i) m.q[i] = f["q"][static_cast<std::size_t>(i)].f32();
    m.vx = f["vx"].f32(), m.vy = f["vy"].f32(), m.vz = f["vz"].f32();
    m.rollspeed = f["rollspeed"].f32(), m.pitchspeed = f["pitchspeed"].f32(),
    m.yawspeed = f["yawspeed"].f32();
    for (std::size_t i = 0; i < 21; ++i) {
      m.pose_covariance[i] = f["pose_covariance"][i].f32();
      m.velocity_covariance[i] = f["velocity_covariance"][i].f32();
    }
    m.frame_id = u8(f["frame_id"]), m.child_frame_id = u8(f["child_frame_id"]);
    m.reset_counter = u8(f["reset_counter"]), m.estimator_type = u8(f["estimator_type"]);
    m.quality = static_cast<std::int8_t>(f["quality"].i64());
    n = encode(m);
  } else if (msg == "COMMAND_LONG") {
    CommandLong m;
    for (int i = 0; i < 7; ++i) m.param[i] = f["param" + std::to_string(i + 1)].f32();
    m.command = static_cast<std::uint16_t>(f["command"].u64());
    m.target_system = u8(f["target_system"]), m.target_component = u8(f["target_component"]);
    m.confirmation = u8(f["confirmation"]);
    n = encode(m);
  } else if (msg == "COMMAND_ACK") {
    CommandAck m;
    m.command = static_cast<std::uint16_t>(f["command"].u64());
    m.result = u8(f["result"]), m.progress = u8(f["progress"]);
    m.result_param2 = static_cast<std::int32_t>(f["result_param2"].i64());
    m.target_system = u8(f["target_system"]), m.target_component = u8(f["target_component"]);
    n = encode(m);
  } else if (msg == "OBSTACLE_DISTANCE") {
    ObstacleDistance m;
    m.time_usec = f["time_usec"].u64();
    for (std::size_t i = 0; i < 72; ++i) m.distances[i] = static_cast<std::uint16_t>(f["distances"][i].u64());
    m.min_distance = static_cast<std::uint16_t>(f["min_distance"].u64());
    m.max_distance = static_cast<std::uint16_t>(f["max_distance"].u64());
    m.sensor_type = u8(f["sensor_type"]), m.increment = u8(f["increment"]);
    m.increment_f = f["increment_f"].f32(), m.angle_offset = f["angle_offset"].f32();
    m.frame = u8(f["frame"]);
    n = encode(m);
  } else {
    ADD_FAILURE() << "vector for a message this test does not know: " << msg;
  }
  return std::vector<std::uint8_t>(out, out + n);
}

// Parses the golden frame and checks every field against the vector.
void decode_vector(const Json& v) {
  const auto bytes = cella::test::from_hex(v["expected"]["frame_hex"].str());
  const Json& f = v["fields"];
  Parser parser;
  Frame frame;
  {
    cella::test::AllocationGuard guard("mavlink parse");
    ASSERT_EQ(parser.feed(bytes.data(), bytes.size()), bytes.size());
    ASSERT_EQ(parser.next(frame), ParseResult::Frame);
    EXPECT_EQ(parser.next(frame), ParseResult::NeedMore);
  }
  EXPECT_EQ(parser.counters().frames_ok, 1u);
  EXPECT_EQ(parser.counters().frame_bytes, bytes.size());
  EXPECT_EQ(frame.msgid, v["msgid"].u64());
  EXPECT_EQ(frame.len, v["expected"]["payload_len"].u64());
  EXPECT_EQ(frame.seq, v["header"]["seq"].u64());
  EXPECT_EQ(frame.sysid, v["header"]["sysid"].u64());
  EXPECT_EQ(frame.compid, v["header"]["compid"].u64());
  EXPECT_EQ(frame.checksum, std::stoul(v["expected"]["crc_value_hex"].str(), nullptr, 16));
  std::uint8_t wire[kMaxFrameLen];
  ASSERT_EQ(frame.to_wire(wire, sizeof wire), bytes.size());
  EXPECT_EQ(cella::test::to_hex(wire, bytes.size()), v["expected"]["frame_hex"].str());

  const std::string msg = v["message"].str();
  if (msg == "HEARTBEAT") {
    Heartbeat m;
    ASSERT_TRUE(decode_message(frame, m));
    EXPECT_EQ(m.type, f["type"].u64());
    EXPECT_EQ(m.autopilot, f["autopilot"].u64());
    EXPECT_EQ(m.base_mode, f["base_mode"].u64());
    EXPECT_EQ(m.custom_mode, f["custom_mode"].u64());
    EXPECT_EQ(m.system_status, f["system_status"].u64());
    EXPECT_EQ(m.mavlink_version, f["mavlink_version"].u64());
  } else if (msg == "SET_MODE") {
    SetMode m;
    ASSERT_TRUE(decode_message(frame, m));
    EXPECT_EQ(m.target_system, f["target_system"].u64());
    EXPECT_EQ(m.base_mode, f["base_mode"].u64());
    EXPECT_EQ(m.custom_mode, f["custom_mode"].u64());
  } else if (msg == "SET_POSITION_TARGET_LOCAL_NED") {
    SetPositionTargetLocalNed m;
    ASSERT_TRUE(decode_message(frame, m));
    check_target(m, f);
    EXPECT_EQ(m.target_system, f["target_system"].u64());
    EXPECT_EQ(m.target_component, f["target_component"].u64());
  } else if (msg == "POSITION_TARGET_LOCAL_NED") {
    PositionTargetLocalNed m;
    ASSERT_TRUE(decode_message(frame, m));
    check_target(m, f);
  } else if (msg == "LOCAL_POSITION_NED") {
    LocalPositionNed m;
    ASSERT_TRUE(decode_message(frame, m));
    EXPECT_EQ(m.time_boot_ms, f["time_boot_ms"].u64());
    expect_same_float(m.x, f["x"], "x");
    expect_same_float(m.y, f["y"], "y");
    expect_same_float(m.z, f["z"], "z");
    expect_same_float(m.vx, f["vx"], "vx");
    expect_same_float(m.vy, f["vy"], "vy");
    expect_same_float(m.vz, f["vz"], "vz");
  } else if (msg == "ODOMETRY") {
    Odometry m;
    ASSERT_TRUE(decode_message(frame, m));
    EXPECT_EQ(m.time_usec, f["time_usec"].u64());
    expect_same_float(m.x, f["x"], "x");
    expect_same_float(m.y, f["y"], "y");
    expect_same_float(m.z, f["z"], "z");
    for (std::size_t i = 0; i < 4; ++i) expect_same_float(m.q[i], f["q"][i], "q");
    expect_same_float(m.vx, f["vx"], "vx");
    expect_same_float(m.vz, f["vz"], "vz");
    expect_same_float(m.yawspeed, f["yawspeed"], "yawspeed");
    for (std::size_t i = 0; i < 21; ++i) {
      expect_same_float(m.pose_covariance[i], f["pose_covariance"][i], "pose_covariance");
      expect_same_float(m.velocity_covariance[i], f["velocity_covariance"][i], "velocity_covariance");
    }
    EXPECT_EQ(m.frame_id, f["frame_id"].u64());
    EXPECT_EQ(m.child_frame_id, f["child_frame_id"].u64());
    EXPECT_EQ(m.reset_counter, f["reset_counter"].u64());
    EXPECT_EQ(m.estimator_type, f["estimator_type"].u64());
    EXPECT_EQ(m.quality, f["quality"].i64());
  } else if (msg == "COMMAND_LONG") {
    CommandLong m;
    ASSERT_TRUE(decode_message(frame, m));
    for (int i = 0; i < 7; ++i) expect_same_float(m.param[i], f["param" + std::to_string(i + 1)], "param");
    EXPECT_EQ(m.command, f["command"].u64());
    EXPECT_EQ(m.target_system, f["target_system"].u64());
    EXPECT_EQ(m.target_component, f["target_component"].u64());
    EXPECT_EQ(m.confirmation, f["confirmation"].u64());
  } else if (msg == "COMMAND_ACK") {
    CommandAck m;
    ASSERT_TRUE(decode_message(frame, m));
    EXPECT_EQ(m.command, f["command"].u64());
    EXPECT_EQ(m.result, f["result"].u64());
    EXPECT_EQ(m.progress, f["progress"].u64());
    EXPECT_EQ(m.result_param2, f["result_param2"].i64());
    EXPECT_EQ(m.target_system, f["target_system"].u64());
    EXPECT_EQ(m.target_component, f["target_component"].u64());
  } else if (msg == "OBSTACLE_DISTANCE") {
    ObstacleDistance m;
    ASSERT_TRUE(decode_message(frame, m));
    EXPECT_EQ(m.time_usec, f["time_usec"].u64());
    for (std::size_t i = 0; i < 72; ++i) EXPECT_EQ(m.distances[i], f["distances"][i].u64());
    EXPECT_EQ(m.min_distance, f["min_distance"].u64());
    EXPECT_EQ(m.max_distance, f["max_distance"].u64());
    EXPECT_EQ(m.sensor_type, f["sensor_type"].u64());
    EXPECT_EQ(m.increment, f["increment"].u64());
    expect_same_float(m.increment_f, f["increment_f"], "increment_f");
    expect_same_float(m.angle_offset, f["angle_offset"], "angle_offset");
    EXPECT_EQ(m.frame, f["frame"].u64());
  } else {
    ADD_FAILURE() << "unknown message " << msg;
  }
}

TEST(MavlinkVectors, FileHasTheExpectedCases) {
  EXPECT_EQ(vectors().size(), 19u);
}

TEST(MavlinkVectors, EveryFrameIsReproducedByteForByte) {
  int frames = 0;
  for (const Json& v : vectors().items) {
    if (v.has("kind") && v["kind"].str() == "crc_check") continue;
    SCOPED_TRACE(v["name"].str());
    const auto got = encode_vector(v);
    EXPECT_EQ(cella::test::to_hex(got.data(), got.size()), v["expected"]["frame_hex"].str());
    ++frames;
  }
  EXPECT_EQ(frames, 18);
}

TEST(MavlinkVectors, EveryFrameDecodesBackToItsFields) {
  for (const Json& v : vectors().items) {
    if (v.has("kind") && v["kind"].str() == "crc_check") continue;
    SCOPED_TRACE(v["name"].str());
    decode_vector(v);
  }
}

TEST(MavlinkVectors, CrcCheckValue) {
  for (const Json& v : vectors().items) {
    if (!v.has("kind") || v["kind"].str() != "crc_check") continue;
    const std::string in = v["fields"]["input_ascii"].str();
    const auto crc =
        cella::drivers::crc16_mcrf4xx(reinterpret_cast<const std::uint8_t*>(in.data()), in.size());
    EXPECT_EQ(crc, std::stoul(v["expected"]["crc_hex"].str(), nullptr, 16));
  }
}

}  // namespace
