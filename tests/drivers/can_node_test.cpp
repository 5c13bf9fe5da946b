// The CAN side against real peers' expectations: GetNodeInfo answered (reassembled and checked
// here with a CRC and a byte parser of the test's own, against the DSDL layout of
// uavcan.protocol.GetNodeInfo and the request frame in shared/protocol-vectors/dronecan.json),
// NodeStatus health and mode, the VESC status-stream watch, and the configuration checks
// (VESC ids 0..254, AP_Periph actuator ids 1..16, node ids 1..125).
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/drivers/car_actuation.hpp"
#include "mini_json.hpp"
#include "test_doubles.hpp"

namespace {

using namespace cella::drivers;
namespace dc = cella::drivers::dronecan;
using cella::port::CanFrame;
using cella::test::Json;

// ---- independent checks ------------------------------------------------------------------

// CRC-16/CCITT-FALSE, bit by bit (the driver's crc16.cpp is table-driven).
std::uint16_t crc_ccitt(std::uint16_t crc, const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (p[i] << 8));
    for (int b = 0; b < 8; ++b)
      crc = static_cast<std::uint16_t>((crc & 0x8000u) ? (crc << 1) ^ 0x1021u : crc << 1);
  }
  return crc;
}
std::uint16_t seed_of(std::uint64_t signature) {
  std::uint8_t b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(signature >> (8 * i));
  return crc_ccitt(0xFFFF, b, 8);
}

const Json& vector_named(const std::string& name) {
  static const Json j = cella::test::load_json(cella::test::vectors_dir() + "/dronecan.json");
  for (const Json& v : j.items)
    if (v["name"].str() == name) return v;
  ADD_FAILURE() << "no vector " << name;
  std::abort();
}

CanFrame frame_from_vector(const Json& v) {
  const Json& f = v["expected"]["frames"][0];
  CanFrame out;
  out.extended = true;
  out.id = static_cast<std::uint32_t>(std::stoul(f["can_id_hex"].str(), nullptr, 16));
  const auto data = cella::test::from_hex(f["data_hex"].str());
  out.dlc = static_cast<std::uint8_t>(data.size());
  std::memcpy(out.data, data.data(), data.size());
  return out;
}

// One multi-frame transfer taken apart by the transport rules of the DroneCAN spec (tail
// byte SOT 0x80, EOT 0x40, toggle 0x20 from 0, transfer id in the low 5 bits; CRC first, LE).
struct Reassembled {
  bool ok = false;
  std::string why;
  std::vector<std::uint8_t> payload;
  std::size_t frames = 0;
};
Reassembled reassemble(const std::vector<CanFrame>& frames, std::uint8_t transfer_id,
                       std::uint64_t signature) {
  Reassembled r;
  std::vector<std::uint8_t> stream;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const CanFrame& f = frames[k];
    if (f.dlc == 0) return r.why = "empty frame", r;
    const std::uint8_t tail = f.data[f.dlc - 1];
    const bool sot = tail & 0x80, eot = tail & 0x40, toggle = tail & 0x20;
    if (sot != (k == 0)) return r.why = "SOT on frame " + std::to_string(k), r;
    if (eot != (k + 1 == frames.size())) return r.why = "EOT on frame " + std::to_string(k), r;
    if (toggle != (k % 2 == 1)) return r.why = "toggle on frame " + std::to_string(k), r;
    if ((tail & 0x1F) != transfer_id) return r.why = "transfer id on frame " + std::to_string(k), r;
    if (!eot && f.dlc != 8) return r.why = "short non-final frame " + std::to_string(k), r;
    stream.insert(stream.end(), f.data, f.data + f.dlc - 1);
  }
  if (frames.size() < 2 || stream.size() < 2) return r.why = "not a multi-frame transfer", r;
  const std::uint16_t crc = static_cast<std::uint16_t>(stream[0] | (stream[1] << 8));
  r.payload.assign(stream.begin() + 2, stream.end());
  if (crc_ccitt(seed_of(signature), r.payload.data(), r.payload.size()) != crc)
    return r.why = "transfer CRC", r;
  r.frames = frames.size();
  r.ok = true;
  return r;
}

// uavcan.protocol.GetNodeInfo response, by byte offset (every field is byte-aligned, DSDL).
struct NodeInfoFields {
  std::uint32_t uptime = 0;
  unsigned health = 0, mode = 0, sub_mode = 0;
  std::uint16_t vendor = 0;
  unsigned sw_major = 0, sw_minor = 0, flags = 0;
  std::uint32_t vcs = 0;
  std::uint64_t image_crc = 0;
  unsigned hw_major = 0, hw_minor = 0;
  std::vector<std::uint8_t> uid;
  unsigned coa_len = 0;
  std::string name;
};
std::uint64_t le(const std::vector<std::uint8_t>& p, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[at + i]) << (8 * i);
  return v;
}
NodeInfoFields parse_node_info(const std::vector<std::uint8_t>& p) {
  NodeInfoFields f;
  if (p.size() < 41) return f;
  f.uptime = static_cast<std::uint32_t>(le(p, 0, 4));
  f.health = p[4] >> 6, f.mode = (p[4] >> 3) & 7u, f.sub_mode = p[4] & 7u;  // MSB first: uint2, uint3, uint3
  f.vendor = static_cast<std::uint16_t>(le(p, 5, 2));
  f.sw_major = p[7], f.sw_minor = p[8], f.flags = p[9];
  f.vcs = static_cast<std::uint32_t>(le(p, 10, 4));
  f.image_crc = le(p, 14, 8);
  f.hw_major = p[22], f.hw_minor = p[23];
  f.uid.assign(p.begin() + 24, p.begin() + 40);
  f.coa_len = p[40];
  f.name.assign(p.begin() + 41 + f.coa_len, p.end());
  return f;
}

// The response's 29-bit id, from the transport rules: priority, service type id, request bit
// 0, destination, service bit, source.
std::uint32_t response_id(std::uint8_t priority, std::uint8_t dest, std::uint8_t src) {
  return (std::uint32_t{priority} << 24) | (1u << 16) | (std::uint32_t{dest} << 8) | 0x80u | src;
}

struct Rig {
  std::unique_ptr<cella::test::RecordingCanBus> bus = std::make_unique<cella::test::RecordingCanBus>();
  cella::test::ManualClock clock;
  std::unique_ptr<CarActuation> car;
  explicit Rig(const CarActuationConfig& cfg) { car = std::make_unique<CarActuation>(*bus, clock, cfg); }
  void poll_once() {
    cella::test::AllocationGuard guard("CarActuation::poll");
    car->poll();
  }
  void run_for(cella::port::Micros us, cella::port::Micros step = 5000) {
    const auto end = clock.now + us;
    while (clock.now < end) {
      poll_once();
      clock.now += step;
    }
  }
  std::vector<CanFrame> sent_with_id(std::uint32_t id, std::size_t from = 0) const {
    std::vector<CanFrame> out;
    for (std::size_t i = from; i < bus->sent_count; ++i)
      if (bus->sent[i].extended && bus->sent[i].id == id) out.push_back(bus->sent[i]);
    return out;
  }
  // The NodeStatus broadcasts (id 341, single frame), as raw payload bytes.
  std::vector<std::vector<std::uint8_t>> node_statuses(std::size_t from = 0) const {
    std::vector<std::vector<std::uint8_t>> out;
    for (std::size_t i = from; i < bus->sent_count; ++i) {
      const CanFrame& f = bus->sent[i];
      if (f.extended && ((f.id >> 8) & 0xFFFFu) == 341u && (f.id & 0x80u) == 0)
        out.emplace_back(f.data, f.data + 7);
    }
    return out;
  }
};

CanFrame status1(std::uint8_t controller_id) {
  CanFrame st;
  st.extended = true, st.id = (9u << 8) | controller_id, st.dlc = 8;
  return st;
}

// ---- GetNodeInfo ---------------------------------------------------------------------------

TEST(GetNodeInfo, TheVectorRequestGetsAResponseThatMatchesTheDsdlLayout) {
  const Json& v = vector_named("service_getnodeinfo_request");
  const std::uint64_t signature = std::stoull(v["data_type_signature"].str(), nullptr, 16);
  // The test's own CRC agrees with the vectors before it judges the driver.
  EXPECT_EQ(seed_of(signature), std::stoul(v["transfer_crc_seed"].str(), nullptr, 16));
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc_ccitt(0xFFFF, check, 9), 0x29B1);

  const Json& t = v["transfer"];
  const auto requester = static_cast<std::uint8_t>(t["source_node_id"].u64());
  const auto us = static_cast<std::uint8_t>(t["dest_node_id"].u64());
  const auto tid = static_cast<std::uint8_t>(t["transfer_id"].u64());
  const auto prio = static_cast<std::uint8_t>(t["priority"].u64());

  CarActuationConfig cfg;
  cfg.node_id = us;
  cfg.software_version_major = 3, cfg.software_version_minor = 7;
  cfg.has_vcs_commit = true, cfg.vcs_commit = 0xDEADBEEFu;
  cfg.hardware_version_major = 2, cfg.hardware_version_minor = 1;
  for (int i = 0; i < 16; ++i) cfg.unique_id[i] = static_cast<std::uint8_t>(0xA0 + i);
  const std::string name = "org.cella.planner";
  Rig rig(cfg);
  rig.clock.now = 4200000;  // uptime 4 s at the answer
  rig.bus->inject(frame_from_vector(v));
  rig.poll_once();

  const auto frames = rig.sent_with_id(response_id(prio, requester, us));
  const Reassembled r = reassemble(frames, tid, signature);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.payload.size(), 41u + name.size());  // 7 + 15 + 19 + name, no length prefix on name
  EXPECT_EQ(r.frames, (r.payload.size() + 2 + 6) / 7);
  const NodeInfoFields f = parse_node_info(r.payload);
  // The status part is this node's NodeStatus now: 4 s up, and no VESC STATUS frame for 4.2 s
  // (> 500 ms): health Warning with the driver's reason bit, mode Operational.
  EXPECT_EQ(f.uptime, 4u);
  EXPECT_EQ(f.health, 1u);
  EXPECT_EQ(f.mode, 0u);
  EXPECT_EQ(f.sub_mode, 0u);
  EXPECT_EQ(f.vendor, CarActuation::kStatusVescStatusMissing);
  EXPECT_EQ(f.sw_major, 3u);
  EXPECT_EQ(f.sw_minor, 7u);
  EXPECT_EQ(f.flags, 1u);  // OPTIONAL_FIELD_FLAG_VCS_COMMIT
  EXPECT_EQ(f.vcs, 0xDEADBEEFu);
  EXPECT_EQ(f.image_crc, 0u);
  EXPECT_EQ(f.hw_major, 2u);
  EXPECT_EQ(f.hw_minor, 1u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(f.uid[static_cast<std::size_t>(i)], 0xA0 + i);
  EXPECT_EQ(f.coa_len, 0u);
  EXPECT_EQ(f.name, name);
  EXPECT_EQ(rig.car->node_info_counters().requests, 1u);
  EXPECT_EQ(rig.car->node_info_counters().responses, 1u);
}

}  // namespace
