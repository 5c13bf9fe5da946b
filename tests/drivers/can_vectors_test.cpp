// Every vector in shared/protocol-vectors/dronecan.json and vesc.json: our encoders give the
// frames byte for byte (id, dlc, data) from the vector's fields; our decoders / reassembler
// give the fields back. The VESC rounding policy is pinned by the -3.3 A vector.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_guard.hpp"
#include "cella/drivers/byte_order.hpp"
#include "cella/drivers/crc16.hpp"
#include "cella/drivers/dronecan.hpp"
#include "cella/drivers/vesc.hpp"
#include "mini_json.hpp"

namespace {

using cella::port::CanFrame;
using cella::test::Json;
namespace dc = cella::drivers::dronecan;
namespace vesc = cella::drivers::vesc;

const Json& dronecan_vectors() {
  static const Json j = cella::test::load_json(cella::test::vectors_dir() + "/dronecan.json");
  return j;
}
const Json& vesc_vectors() {
  static const Json j = cella::test::load_json(cella::test::vectors_dir() + "/vesc.json");
  return j;
}

std::string frame_hex(const CanFrame& f) {
  return cella::test::to_hex(f.data, f.dlc);
}
std::uint32_t hex32(const std::string& s) {
  return static_cast<std::uint32_t>(std::stoul(s, nullptr, 16));
}

// ------------------------------------------------------------------------ DroneCAN

struct Encoded {
  std::vector<std::uint8_t> payload;
  std::vector<CanFrame> frames;
};

Encoded encode_dronecan(const Json& v) {
  const std::string type = v["data_type"].str();
  const Json& f = v["fields"];
  const Json& t = v["transfer"];
  std::uint8_t buf[64] = {};
  std::size_t n = 0;
  std::uint64_t signature = std::stoull(v["data_type_signature"].str(), nullptr, 16);
  dc::RawCommand raw;
  dc::ArrayCommand arr;
  dc::NodeStatus ns;
  dc::EscStatus es;
  if (type == "uavcan.equipment.esc.RawCommand") {
    for (const Json& c : f["cmd"].items) EXPECT_TRUE(raw.cmd.push_back(static_cast<std::int16_t>(c.i64())));
    EXPECT_EQ(signature, dc::RawCommand::kSignature);
  } else if (type == "uavcan.equipment.actuator.ArrayCommand") {
    for (const Json& c : f["commands"].items) {
      dc::ActuatorCommand a;
      a.actuator_id = static_cast<std::uint8_t>(c["actuator_id"].u64());
      a.command_type = static_cast<std::uint8_t>(c["command_type"].u64());
      a.command_value = c["command_value"].f32();
      EXPECT_TRUE(arr.commands.push_back(a));
    }
    EXPECT_EQ(signature, dc::ArrayCommand::kSignature);
  } else if (type == "uavcan.protocol.NodeStatus") {
    ns.uptime_sec = static_cast<std::uint32_t>(f["uptime_sec"].u64());
    ns.health = static_cast<std::uint8_t>(f["health"].u64());
    ns.mode = static_cast<std::uint8_t>(f["mode"].u64());
    ns.sub_mode = static_cast<std::uint8_t>(f["sub_mode"].u64());
    ns.vendor_specific_status_code = static_cast<std::uint16_t>(f["vendor_specific_status_code"].u64());
    EXPECT_EQ(signature, dc::NodeStatus::kSignature);
  } else if (type == "uavcan.equipment.esc.Status") {
    es.error_count = static_cast<std::uint32_t>(f["error_count"].u64());
    es.voltage = f["voltage"].f32(), es.current = f["current"].f32(), es.temperature = f["temperature"].f32();
    es.rpm = static_cast<std::int32_t>(f["rpm"].i64());
    es.power_rating_pct = static_cast<std::uint8_t>(f["power_rating_pct"].u64());
    es.esc_index = static_cast<std::uint8_t>(f["esc_index"].u64());
    EXPECT_EQ(signature, dc::EscStatus::kSignature);
  }
  dc::TransferMeta meta;
  meta.priority = static_cast<std::uint8_t>(t["priority"].u64());
  meta.source_node_id = static_cast<std::uint8_t>(t["source_node_id"].u64());
  meta.transfer_id = static_cast<std::uint8_t>(t["transfer_id"].u64());
  meta.data_type_id = static_cast<std::uint16_t>(v["data_type_id"].u64());
  if (t["service"].boolean) {
    meta.kind = t["request"].boolean ? dc::TransferKind::Request : dc::TransferKind::Response;
    meta.dest_node_id = static_cast<std::uint8_t>(t["dest_node_id"].u64());
  }
  CanFrame frames[8];
  std::size_t count = 0;
  {
    cella::test::AllocationGuard guard("dronecan encode");
    if (type == "uavcan.equipment.esc.RawCommand") n = raw.encode(buf, sizeof buf);
    if (type == "uavcan.equipment.actuator.ArrayCommand") n = arr.encode(buf, sizeof buf);
    if (type == "uavcan.protocol.NodeStatus") n = ns.encode(buf, sizeof buf);
    if (type == "uavcan.equipment.esc.Status") n = es.encode(buf, sizeof buf);
    if (type == "uavcan.protocol.param.GetSet.Request") {
      n = dc::encode_param_getset_read(static_cast<std::uint16_t>(f["index"].u64()), buf, sizeof buf);
    }
    count = dc::encode_transfer(meta, signature, buf, n, frames, 8);
  }
  return {std::vector<std::uint8_t>(buf, buf + n), std::vector<CanFrame>(frames, frames + count)};
}

TEST(DroneCanVectors, FileHasTheExpectedCases) {
  EXPECT_EQ(dronecan_vectors().size(), 14u);
}

TEST(DroneCanVectors, EveryTransferIsReproducedFrameForFrame) {
  int transfers = 0, frames = 0;
  for (const Json& v : dronecan_vectors().items) {
    if (v.has("kind")) continue;
    SCOPED_TRACE(v["name"].str());
    const Encoded e = encode_dronecan(v);
    EXPECT_EQ(cella::test::to_hex(e.payload.data(), e.payload.size()), v["expected"]["payload_hex"].str());
    const Json& want = v["expected"]["frames"];
    ASSERT_EQ(e.frames.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_TRUE(e.frames[i].extended);
      EXPECT_EQ(e.frames[i].id, hex32(want[i]["can_id_hex"].str()));
      EXPECT_EQ(e.frames[i].id | 0x80000000u, hex32(want[i]["socketcan_can_id_hex"].str()));
      EXPECT_EQ(e.frames[i].dlc, want[i]["dlc"].u64());
      EXPECT_EQ(frame_hex(e.frames[i]), want[i]["data_hex"].str());
      ++frames;
    }
    const std::uint16_t seed = dc::signature_seed(std::stoull(v["data_type_signature"].str(), nullptr, 16));
    EXPECT_EQ(seed, hex32(v["transfer_crc_seed"].str()));
    if (!v["expected"]["transfer_crc_hex"].is_null()) {
      EXPECT_EQ(cella::drivers::crc16_ccitt_false(e.payload.data(), e.payload.size(), seed),
                hex32(v["expected"]["transfer_crc_hex"].str()));
    }
    ++transfers;
  }
  EXPECT_EQ(transfers, 12);
  EXPECT_EQ(frames, 18);  // the README says 19; the file holds 18
}

const dc::DataTypeEntry kTypes[] = {
    {dc::TransferKind::Message, dc::RawCommand::kId, dc::RawCommand::kSignature, dc::RawCommand::kMaxPayload},
    {dc::TransferKind::Message, dc::ArrayCommand::kId, dc::ArrayCommand::kSignature,
     dc::ArrayCommand::kMaxPayload},
    {dc::TransferKind::Message, dc::NodeStatus::kId, dc::NodeStatus::kSignature, dc::NodeStatus::kMaxPayload},
    {dc::TransferKind::Message, dc::EscStatus::kId, dc::EscStatus::kSignature, dc::EscStatus::kMaxPayload},
    {dc::TransferKind::Request, dc::kGetNodeInfoId, dc::kGetNodeInfoSignature, 0},
    {dc::TransferKind::Request, dc::kParamGetSetId, dc::kParamGetSetSignature, 100},
};

TEST(DroneCanVectors, EveryTransferReassemblesAndDecodesBack) {
  for (const Json& v : dronecan_vectors().items) {
    if (v.has("kind")) continue;
    SCOPED_TRACE(v["name"].str());
    const Json& want = v["expected"]["frames"];
    const Json& t = v["transfer"];
    const std::uint8_t local = t.has("dest_node_id") ? static_cast<std::uint8_t>(t["dest_node_id"].u64()) : 1;
    dc::TransferReceiver<64, 4> rx(kTypes, sizeof kTypes / sizeof kTypes[0], local);
    std::vector<CanFrame> frames;
    for (const Json& w : want.items) {
      CanFrame f;
      f.extended = true;
      f.id = hex32(w["can_id_hex"].str());
      const auto d = cella::test::from_hex(w["data_hex"].str());
      f.dlc = static_cast<std::uint8_t>(d.size());
      std::copy(d.begin(), d.end(), f.data);
      frames.push_back(f);
    }
    dc::Transfer<64> out;
    int complete = 0;
    {
      cella::test::AllocationGuard guard("dronecan receive");
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const dc::Accept a = rx.accept(frames[i], 1000 * i, out);
        if (a == dc::Accept::Complete) ++complete;
        EXPECT_EQ(a, i + 1 == frames.size() ? dc::Accept::Complete : dc::Accept::Incomplete);
      }
    }
    ASSERT_EQ(complete, 1);
    EXPECT_EQ(cella::test::to_hex(out.payload, out.len), v["expected"]["payload_hex"].str());
    EXPECT_EQ(out.meta.source_node_id, t["source_node_id"].u64());
    EXPECT_EQ(out.meta.transfer_id, t["transfer_id"].u64());
    EXPECT_EQ(out.meta.priority, t["priority"].u64());
    EXPECT_EQ(out.meta.data_type_id, v["data_type_id"].u64());
    const Json& f = v["fields"];
    const std::string type = v["data_type"].str();
    if (type == "uavcan.equipment.esc.RawCommand") {
      dc::RawCommand m;
      ASSERT_TRUE(dc::RawCommand::decode(out.payload, out.len, m));
      ASSERT_EQ(m.cmd.size(), f["cmd"].size());
      for (std::size_t i = 0; i < m.cmd.size(); ++i) EXPECT_EQ(m.cmd[i], f["cmd"][i].i64());
    } else if (type == "uavcan.equipment.actuator.ArrayCommand") {
      dc::ArrayCommand m;
      ASSERT_TRUE(dc::ArrayCommand::decode(out.payload, out.len, m));
      ASSERT_EQ(m.commands.size(), f["commands"].size());
      for (std::size_t i = 0; i < m.commands.size(); ++i) {
        EXPECT_EQ(m.commands[i].actuator_id, f["commands"][i]["actuator_id"].u64());
        EXPECT_EQ(m.commands[i].command_type, f["commands"][i]["command_type"].u64());
        EXPECT_EQ(m.commands[i].command_value, f["commands"][i]["command_value"].f32());
      }
    } else if (type == "uavcan.protocol.NodeStatus") {
      dc::NodeStatus m;
      ASSERT_TRUE(dc::NodeStatus::decode(out.payload, out.len, m));
      EXPECT_EQ(m.uptime_sec, f["uptime_sec"].u64());
      EXPECT_EQ(m.health, f["health"].u64());
      EXPECT_EQ(m.mode, f["mode"].u64());
      EXPECT_EQ(m.sub_mode, f["sub_mode"].u64());
      EXPECT_EQ(m.vendor_specific_status_code, f["vendor_specific_status_code"].u64());
    } else if (type == "uavcan.equipment.esc.Status") {
      dc::EscStatus m;
      ASSERT_TRUE(dc::EscStatus::decode(out.payload, out.len, m));
      EXPECT_EQ(m.error_count, f["error_count"].u64());
      EXPECT_EQ(m.voltage, f["voltage"].f32());
      EXPECT_EQ(m.current, f["current"].f32());
      EXPECT_EQ(m.temperature, f["temperature"].f32());
      EXPECT_EQ(m.rpm, f["rpm"].i64());
      EXPECT_EQ(m.power_rating_pct, f["power_rating_pct"].u64());
      EXPECT_EQ(m.esc_index, f["esc_index"].u64());
    } else if (type == "uavcan.protocol.param.GetSet.Request") {
      dc::BitReader r(out.payload, out.len);
      EXPECT_EQ(r.read_unsigned(13), f["index"].u64());
      EXPECT_EQ(r.read_unsigned(3), 0u);  // Value.empty
      EXPECT_EQ(out.meta.kind, dc::TransferKind::Request);
    } else {
      EXPECT_EQ(out.len, 0u);  // GetNodeInfo request: empty
      EXPECT_EQ(out.meta.kind, dc::TransferKind::Request);
      EXPECT_EQ(out.meta.dest_node_id, t["dest_node_id"].u64());
    }
  }
}

TEST(DroneCanVectors, CrcChecks) {
  int checks = 0;
  for (const Json& v : dronecan_vectors().items) {
    if (!v.has("kind")) continue;
    const Json& f = v["fields"];
    if (f.has("input_ascii")) {
      const std::string in = f["input_ascii"].str();
      EXPECT_EQ(
          cella::drivers::crc16_ccitt_false(reinterpret_cast<const std::uint8_t*>(in.data()), in.size()),
          hex32(v["expected"]["crc_hex"].str()));
    } else {
      EXPECT_EQ(dc::signature_seed(std::stoull(f["data_type_signature"].str(), nullptr, 16)),
                hex32(v["expected"]["crc_hex"].str()));
    }
    ++checks;
  }
  EXPECT_EQ(checks, 2);
}

// ------------------------------------------------------------------------ VESC

cella::Result<CanFrame, vesc::VescError> encode_vesc(const Json& v, vesc::Rounding r) {
  const Json& f = v["fields"];
  const auto id = static_cast<std::uint8_t>(v["controller_id"].u64());
  const std::string p = v["packet"].str();
  if (p == "CAN_PACKET_SET_DUTY") return vesc::set_duty(id, f["duty"].f32(), r);
  if (p == "CAN_PACKET_SET_CURRENT") return vesc::set_current(id, f["current_A"].f32(), r);
  if (p == "CAN_PACKET_SET_CURRENT_BRAKE") return vesc::set_current_brake(id, f["brake_current_A"].f32(), r);
  if (p == "CAN_PACKET_SET_RPM") return vesc::set_rpm(id, f["erpm"].f32(), r);
  if (p == "CAN_PACKET_SET_POS") return vesc::set_pos(id, f["pos_deg"].f32(), r);
  if (p == "CAN_PACKET_SET_CURRENT_REL") {
    return vesc::set_current_rel(id, f["current_rel"].f32(),
                                 f.has("off_delay_s") ? f["off_delay_s"].f32() : -1.0f, r);
  }
  if (p == "CAN_PACKET_SET_CURRENT_BRAKE_REL")
    return vesc::set_current_brake_rel(id, f["brake_current_rel"].f32(), r);
  if (p == "CAN_PACKET_SET_CURRENT_HANDBRAKE") {
    return vesc::set_current_handbrake(id, f["handbrake_current_A"].f32(), r);
  }
  ADD_FAILURE() << "unknown packet " << p;
  return cella::Result<CanFrame, vesc::VescError>::fail(vesc::VescError::NotVesc);
}

TEST(VescVectors, FileHasTheExpectedCases) {
  EXPECT_EQ(vesc_vectors().size(), 27u);
}

TEST(VescVectors, FirmwareRoundingReproducesEveryCommandByteForByte) {
  int n = 0;
  for (const Json& v : vesc_vectors().items) {
    if (v["kind"].str() != "command") continue;
    SCOPED_TRACE(v["name"].str());
    const auto r = encode_vesc(v, vesc::Rounding::TowardZeroLikeFirmware);
    ASSERT_TRUE(r.has_value());
    EXPECT_TRUE(r.value().extended);
    EXPECT_EQ(r.value().id, hex32(v["expected"]["can_id_hex"].str()));
    EXPECT_EQ(r.value().dlc, v["expected"]["dlc"].u64());
    EXPECT_EQ(frame_hex(r.value()), v["expected"]["data_hex"].str());
    ++n;
  }
  EXPECT_EQ(n, 12);
}

// The default policy rounds to nearest; it differs from the firmware only where the
// firmware's truncation loses a unit (the -3.3 A vector), by exactly one count.
TEST(VescVectors, NearestRoundingDiffersOnlyOnTheTruncationVector) {
  for (const Json& v : vesc_vectors().items) {
    if (v["kind"].str() != "command") continue;
    SCOPED_TRACE(v["name"].str());
    const auto r = encode_vesc(v, vesc::Rounding::Nearest);
    ASSERT_TRUE(r.has_value());
    if (v["name"].str() == "set_current_neg3p3A_truncation_id1") {
      EXPECT_EQ(frame_hex(r.value()), "fffff31c");  // -3300 mA
    } else {
      EXPECT_EQ(frame_hex(r.value()), v["expected"]["data_hex"].str());
    }
  }
}

TEST(VescVectors, EveryStatusDecodes) {
  int n = 0;
  for (const Json& v : vesc_vectors().items) {
    if (v["kind"].str() != "status_decode") continue;
    SCOPED_TRACE(v["name"].str());
    CanFrame f;
    f.extended = true;
    f.id = hex32(v["expected"]["can_id_hex"].str());
    const auto d = cella::test::from_hex(v["expected"]["data_hex"].str());
    f.dlc = static_cast<std::uint8_t>(d.size());
    std::copy(d.begin(), d.end(), f.data);
    cella::Result<vesc::StatusFrame, vesc::VescError> r = vesc::decode_status(f);
    ASSERT_TRUE(r.has_value());
    const vesc::StatusFrame& s = r.value();
    EXPECT_EQ(s.controller_id, v["controller_id"].u64());
    const Json& want = v["decoded"];
    std::vector<std::pair<const char*, float>> got;
    switch (s.packet) {
      case vesc::PacketId::Status1:
        got = {{"erpm", s.erpm}, {"current_A", s.current_a}, {"duty", s.duty}};
        break;
      case vesc::PacketId::Status2:
        got = {{"amp_hours", s.amp_hours}, {"amp_hours_charged", s.amp_hours_charged}};
        break;
      case vesc::PacketId::Status3:
        got = {{"watt_hours", s.watt_hours}, {"watt_hours_charged", s.watt_hours_charged}};
        break;
      case vesc::PacketId::Status4:
        got = {{"temp_fet_C", s.temp_fet_c},
               {"temp_motor_C", s.temp_motor_c},
               {"current_in_A", s.current_in_a},
               {"pid_pos_deg", s.pid_pos_deg}};
        break;
      case vesc::PacketId::Status5:
        got = {{"tachometer", static_cast<float>(s.tachometer)}, {"v_in_V", s.v_in_v}};
        break;
      default:
        got = {{"adc1_V", s.adc1_v}, {"adc2_V", s.adc2_v}, {"adc3_V", s.adc3_v}, {"ppm", s.ppm}};
    }
    EXPECT_EQ(got.size(), want.size());
    for (auto& [k, value] : got)
      EXPECT_NEAR(value, want[k].num(), 1e-6 * (1.0 + std::fabs(want[k].num()))) << k;
    ++n;
  }
  EXPECT_EQ(n, 7);
}

TEST(VescVectors, EveryUartPacketIsReproduced) {
  int n = 0;
  for (const Json& v : vesc_vectors().items) {
    const std::string kind = v["kind"].str();
    if (kind == "crc_check") {
      const std::string in = v["fields"]["input_ascii"].str();
      EXPECT_EQ(cella::drivers::crc16_xmodem(reinterpret_cast<const std::uint8_t*>(in.data()), in.size()),
                hex32(v["expected"]["crc_hex"].str()));
      continue;
    }
    if (kind != "uart_command") continue;
    SCOPED_TRACE(v["name"].str());
    // The payload is built from the fields (command id + big-endian value), not copied.
    const Json& f = v["fields"];
    std::vector<std::uint8_t> payload{static_cast<std::uint8_t>(v["command_id"].u64())};
    auto append_i32 = [&](std::int32_t x) {
      for (int s = 24; s >= 0; s -= 8)
        payload.push_back(static_cast<std::uint8_t>(static_cast<std::uint32_t>(x) >> s));
    };
    // The CAN encoders' rounding gives the same integers the UART packets carry.
    if (f.has("can_target_id")) payload.push_back(static_cast<std::uint8_t>(f["can_target_id"].u64()));
    if (f.has("can_target_id")) payload.push_back(6);  // inner COMM_SET_CURRENT
    if (f.has("duty"))
      append_i32(cella::drivers::get_i32_be(vesc::set_duty(1, f["duty"].f32()).value().data));
    if (f.has("current_A"))
      append_i32(cella::drivers::get_i32_be(vesc::set_current(1, f["current_A"].f32()).value().data));
    if (f.has("brake_current_A")) {
      append_i32(
          cella::drivers::get_i32_be(vesc::set_current_brake(1, f["brake_current_A"].f32()).value().data));
    }
    if (f.has("erpm")) append_i32(cella::drivers::get_i32_be(vesc::set_rpm(1, f["erpm"].f32()).value().data));
    std::uint8_t out[300];
    const std::size_t len = vesc::uart_packet(payload.data(), payload.size(), out, sizeof out);
    EXPECT_EQ(cella::test::to_hex(out, len), v["expected"]["frame_hex"].str());
    ++n;
  }
  EXPECT_EQ(n, 7);
}

}  // namespace
