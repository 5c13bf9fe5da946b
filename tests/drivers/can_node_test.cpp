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

// The GetNodeInfo data type signature as the vectors give it (not the driver's constant).
std::uint64_t vector_signature() {
  return std::stoull(vector_named("service_getnodeinfo_request")["data_type_signature"].str(), nullptr, 16);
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

// A request with the vector's layout, to another node id or from a given requester.
CanFrame getnodeinfo_request(std::uint8_t from, std::uint8_t to, std::uint8_t tid, std::uint8_t prio = 24) {
  CanFrame f;
  f.extended = true;
  f.id = (std::uint32_t{prio} << 24) | (1u << 16) | (1u << 15) | (std::uint32_t{to} << 8) | 0x80u | from;
  f.dlc = 1;
  f.data[0] = static_cast<std::uint8_t>(0xC0u | tid);
  return f;
}

TEST(GetNodeInfo, DefaultIdentityAndARequestForAnotherNodeIsNotAnswered) {
  CarActuationConfig cfg;  // node 100, "org.cella.planner", the project's version
  Rig rig(cfg);
  rig.bus->inject(getnodeinfo_request(10, 99, 1));         // not us
  rig.bus->inject(getnodeinfo_request(127, 100, 30, 30));  // the GUI tool's usual node id
  rig.poll_once();
  EXPECT_TRUE(rig.sent_with_id(response_id(24, 10, 100)).empty());
  EXPECT_TRUE(rig.sent_with_id(response_id(24, 10, 99)).empty());
  const auto frames = rig.sent_with_id(response_id(30, 127, 100));
  const Reassembled r = reassemble(frames, 30, vector_signature());
  ASSERT_TRUE(r.ok) << r.why;
  const NodeInfoFields f = parse_node_info(r.payload);
  EXPECT_EQ(f.name, "org.cella.planner");
  EXPECT_EQ(f.sw_major, static_cast<unsigned>(CELLA_VERSION_MAJOR));
  EXPECT_EQ(f.sw_minor, static_cast<unsigned>(CELLA_VERSION_MINOR));
  EXPECT_EQ(f.flags, 0u);  // no vcs commit configured: the field is flagged absent
  EXPECT_EQ(f.uid, std::vector<std::uint8_t>(16, 0));
  EXPECT_EQ(f.health, 0u);  // first poll at t=0: the VESC status watch has not timed out yet
  EXPECT_EQ(r.frames, 9u);  // 58 bytes + CRC = 60 = 8 x 7 + 4
  EXPECT_EQ(rig.car->node_info_counters().requests, 1u);
}

TEST(GetNodeInfo, AFullTransmitQueueDelaysTheResponseWithoutBreakingIt) {
  CarActuationConfig cfg;
  cfg.drive = DriveBackend::DroneCanEsc;
  Rig rig(cfg);
  rig.poll_once();  // the first period goes out
  const std::size_t before = rig.bus->sent_count;
  rig.bus->inject(getnodeinfo_request(10, 100, 5));
  rig.bus->refuse_after(before + 3);  // the queue takes 3 more frames, then is full
  rig.clock.now += 1000;              // no command due: only the response is sending
  rig.poll_once();
  EXPECT_EQ(rig.bus->sent_count, before + 3);
  rig.bus->inject(getnodeinfo_request(11, 100, 6));  // arrives while the first still goes out
  rig.poll_once();
  EXPECT_EQ(rig.car->node_info_counters().busy, 1u);
  rig.bus->refuse_after(0);  // drained
  rig.poll_once();
  const Reassembled r = reassemble(rig.sent_with_id(response_id(24, 10, 100)), 5, vector_signature());
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(parse_node_info(r.payload).name, "org.cella.planner");
  EXPECT_TRUE(rig.sent_with_id(response_id(24, 11, 100)).empty());
  EXPECT_EQ(rig.car->node_info_counters().responses, 1u);
  EXPECT_EQ(rig.car->node_info_counters().tx_failed, 0u);
}

TEST(GetNodeInfo, ResponseEncoderRefusesBadNames) {
  dc::GetNodeInfoResponse info;
  std::uint8_t buf[dc::GetNodeInfoResponse::kMaxPayload];
  EXPECT_EQ(info.encode(buf, sizeof buf), 0u);  // no name: "empty string is not a valid node name"
  EXPECT_FALSE(info.set_name("Org.Cella"));
  EXPECT_FALSE(info.set_name("org cella"));
  EXPECT_FALSE(info.set_name(""));
  EXPECT_FALSE(info.set_name(nullptr));
  EXPECT_FALSE(info.set_name(std::string(81, 'a').c_str()));
  EXPECT_TRUE(info.set_name(std::string(80, 'a').c_str()));
  EXPECT_EQ(info.encode(buf, sizeof buf), 121u);
  EXPECT_EQ(info.encode(buf, 120), 0u);  // short buffer
  EXPECT_TRUE(info.set_name("a-b_c.9"));
  EXPECT_EQ(info.encode(buf, sizeof buf), 48u);
}

// ---- NodeStatus ---------------------------------------------------------------------------

TEST(NodeStatusHealth, FollowsTheStackAndKeepsTheWorseOfStackAndDriver) {
  CarActuationConfig cfg;
  cfg.vesc_status_timeout_us = 0;  // no VESC status expected: the driver's own health stays Ok
  Rig rig(cfg);
  rig.run_for(10000);
  auto ns = rig.node_statuses();
  ASSERT_EQ(ns.size(), 1u);
  EXPECT_EQ(ns[0][4], 0x00);  // health Ok, mode Operational: ArduPilot's pre-arm needs both
  EXPECT_TRUE(rig.car->set_health(dc::Health::Warning, dc::Mode::Maintenance));
  rig.run_for(1000000);
  ns = rig.node_statuses();
  ASSERT_EQ(ns.size(), 2u);
  EXPECT_EQ(ns[1][4] >> 6, 1);        // Warning
  EXPECT_EQ((ns[1][4] >> 3) & 7, 2);  // Maintenance
  EXPECT_EQ(ns[1][0], 1);             // uptime 1 s
  EXPECT_TRUE(rig.car->set_health(dc::Health::Critical, dc::Mode::Initialization));
  rig.run_for(1000000);
  ns = rig.node_statuses();
  EXPECT_EQ(ns.back()[4], (3 << 6) | (1 << 3));
  // Reserved modes and out-of-range values are refused and change nothing.
  EXPECT_FALSE(rig.car->set_health(dc::Health::Ok, static_cast<dc::Mode>(5)));
  EXPECT_FALSE(rig.car->set_health(static_cast<dc::Health>(4), dc::Mode::Operational));
  EXPECT_EQ(rig.car->node_status().health, 3u);
  EXPECT_EQ(rig.car->node_status().mode, 1u);
  EXPECT_TRUE(rig.car->set_health(dc::Health::Ok, dc::Mode::Offline));
  EXPECT_EQ(rig.car->node_status().mode, 7u);
}

TEST(NodeStatusHealth, MissingVescStatusIsAWarningTheStackCannotHide) {
  CarActuationConfig cfg;  // VESC drive, status expected within 500 ms
  Rig rig(cfg);
  EXPECT_TRUE(rig.car->set_health(dc::Health::Ok, dc::Mode::Operational));
  rig.run_for(1100000);  // NodeStatus at 0 s and 1 s
  const auto ns = rig.node_statuses();
  ASSERT_EQ(ns.size(), 2u);
  EXPECT_EQ(ns[0][4] >> 6, 0);  // at 0 s nothing was late yet
  EXPECT_EQ(ns[1][4] >> 6, 1);  // at 1 s: Warning
  EXPECT_EQ(ns[1][5] | (ns[1][6] << 8), CarActuation::kStatusVescStatusMissing);
  EXPECT_TRUE(rig.car->set_health(dc::Health::Error, dc::Mode::Operational));
  EXPECT_EQ(rig.car->node_status().health, 2u);  // the worse of the two
}

// ---- VESC status expectation ----------------------------------------------------------------

TEST(VescStatusWatch, MissingAfterTheTimeoutClearedByAFrame) {
  CarActuationConfig cfg;
  cfg.vesc_controller_id = 42;
  cfg.vesc_status_timeout_us = 200000;
  Rig rig(cfg);
  rig.run_for(200000);  // polls at 0..195 ms: never longer than 200 ms silent
  EXPECT_FALSE(rig.car->vesc_status_missing());
  rig.run_for(10000);  // 200 and 205 ms
  EXPECT_TRUE(rig.car->vesc_status_missing());
  EXPECT_EQ(rig.car->vesc_status_watch().lapses(), 1u);
  EXPECT_EQ(rig.car->vesc_status_watch().silence_us(rig.clock.now), 210000u);
  // Another VESC's status does not count; its id is kept for the log.
  rig.bus->inject(status1(7));
  rig.run_for(5000);
  EXPECT_TRUE(rig.car->vesc_status_missing());
  EXPECT_EQ(rig.car->counters().vesc_status_other_id, 1u);
  EXPECT_EQ(rig.car->other_vesc_id(), 7u);
  // Ours clears it, and NodeStatus health with it.
  rig.bus->inject(status1(42));
  rig.run_for(5000);
  EXPECT_FALSE(rig.car->vesc_status_missing());
  EXPECT_EQ(rig.car->node_status().health, 0u);
  EXPECT_EQ(rig.car->node_status().vendor_specific_status_code, 0u);
  EXPECT_EQ(rig.car->vesc_status_watch().frames(), 1u);
  // Silence again: a second lapse.
  rig.run_for(300000);
  EXPECT_TRUE(rig.car->vesc_status_missing());
  EXPECT_EQ(rig.car->vesc_status_watch().lapses(), 2u);
}

TEST(VescStatusWatch, NoExpectationWhenDisabledOrWithoutAVesc) {
  CarActuationConfig off;
  off.vesc_status_timeout_us = 0;
  Rig a(off);
  a.run_for(5000000, 50000);
  EXPECT_FALSE(a.car->vesc_status_missing());
  CarActuationConfig dronecan_drive;
  dronecan_drive.drive = DriveBackend::DroneCanEsc;
  Rig b(dronecan_drive);
  b.run_for(5000000, 50000);
  EXPECT_FALSE(b.car->vesc_status_missing());
  EXPECT_EQ(b.car->node_status().health, 0u);
}

TEST(VescStatusWatch, BoundaryIsStrictlyLongerThanTheTimeout) {
  cella::drivers::vesc::StatusWatch w(1000, 5000);
  EXPECT_FALSE(w.update(6000));  // exactly the timeout
  EXPECT_TRUE(w.update(6001));
  EXPECT_TRUE(w.update(7000));
  EXPECT_EQ(w.lapses(), 1u);  // one lapse, however long
  w.on_frame(7000);
  EXPECT_FALSE(w.missing());
  EXPECT_FALSE(w.update(8000));
  EXPECT_TRUE(w.update(8001));
  EXPECT_EQ(w.lapses(), 2u);
}

// ---- configuration -------------------------------------------------------------------------

TEST(CanConfig, DefaultsTalkToADefaultApPeriphAndPassTheChecks) {
  CarActuationConfig cfg;
  EXPECT_EQ(check(cfg), ConfigError::None);
  EXPECT_EQ(validate(cfg), ActuationError::None);
  Rig rig(cfg);
  rig.car->command(0.0f, 0.5f);
  rig.run_for(20000);
  // The steering ArrayCommand (id 1010) from node 100 to actuator 1 = SERVO1 on AP_Periph.
  bool seen = false;
  for (std::size_t i = 0; i < rig.bus->sent_count; ++i) {
    const CanFrame& f = rig.bus->sent[i];
    if (((f.id >> 8) & 0xFFFFu) == 1010u && (f.id & 0x80u) == 0) {
      EXPECT_EQ(f.id & 0x7Fu, 100u);
      EXPECT_EQ(f.data[0], 1u);  // actuator_id, the first byte of the single Command
      EXPECT_EQ(f.data[1], 0u);  // COMMAND_TYPE_UNITLESS
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
}

TEST(CanConfig, VescIdsTheVescCannotHaveAreRefused) {
  CarActuationConfig cfg;
  cfg.vesc_controller_id = 255;
  EXPECT_EQ(check(cfg), ConfigError::VescControllerId);
  EXPECT_EQ(validate(cfg), ActuationError::BadConfig);
  EXPECT_NE(std::string(describe(ConfigError::VescControllerId)).find("255"), std::string::npos);
  Rig rig(cfg);
  EXPECT_EQ(rig.car->config_check(), ConfigError::VescControllerId);
  EXPECT_EQ(rig.car->command(0.1f, 0.1f), ActuationError::BadConfig);
  rig.bus->inject(getnodeinfo_request(10, cfg.node_id, 1));
  rig.run_for(100000);
  EXPECT_EQ(rig.bus->sent_count, 0u);  // not even NodeStatus or a GetNodeInfo answer
  for (int id : {0, 1, 127, 128, 254}) {
    cfg.vesc_controller_id = static_cast<std::uint8_t>(id);
    EXPECT_EQ(check(cfg), ConfigError::None) << id;
  }
  EXPECT_FALSE(cella::drivers::vesc::valid_controller_id(255));
  EXPECT_TRUE(cella::drivers::vesc::valid_controller_id(0));
}

TEST(CanConfig, ActuatorIdsAreOneBasedForApPeriph) {
  CarActuationConfig cfg;
  for (int id : {0, 17, 255}) {
    cfg.steering_actuator_id = static_cast<std::uint8_t>(id);
    EXPECT_EQ(check(cfg), ConfigError::SteeringActuatorId) << id;
    EXPECT_EQ(validate(cfg), ActuationError::BadConfig) << id;
  }
  for (int id : {1, 2, 16}) {
    cfg.steering_actuator_id = static_cast<std::uint8_t>(id);
    EXPECT_EQ(check(cfg), ConfigError::None) << id;
  }
  EXPECT_NE(std::string(describe(ConfigError::SteeringActuatorId)).find("1..16"), std::string::npos);
  cfg.steering_actuator_id = 0;
  Rig rig(cfg);
  rig.run_for(100000);
  EXPECT_EQ(rig.bus->sent_count, 0u);
}

TEST(CanConfig, NodeIdNameAndStatusTimeoutAreChecked) {
  CarActuationConfig cfg;
  for (int id : {0, 126, 127}) {
    cfg.node_id = static_cast<std::uint8_t>(id);
    EXPECT_EQ(check(cfg), ConfigError::NodeId) << id;
  }
  cfg.node_id = 125;
  EXPECT_EQ(check(cfg), ConfigError::None);
  cfg.node_name = "Cella";
  EXPECT_EQ(check(cfg), ConfigError::NodeName);
  cfg.node_name = nullptr;
  EXPECT_EQ(check(cfg), ConfigError::NodeName);
  cfg.node_name = "com.example.rover-2";
  EXPECT_EQ(check(cfg), ConfigError::None);
  cfg.vesc_status_timeout_us = 999;
  EXPECT_EQ(check(cfg), ConfigError::VescStatusTimeout);
  cfg.vesc_status_timeout_us = 60000001;
  EXPECT_EQ(check(cfg), ConfigError::VescStatusTimeout);
  cfg.vesc_status_timeout_us = 0;
  EXPECT_EQ(check(cfg), ConfigError::None);
  // The previous refusals keep their own reasons.
  cfg.command_period_us = 100000;
  EXPECT_EQ(check(cfg), ConfigError::CommandPeriod);
  // Every error has its own line.
  std::vector<std::string> lines;
  for (int e = 0; e <= static_cast<int>(ConfigError::NodeName); ++e)
    lines.emplace_back(describe(static_cast<ConfigError>(e)));
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (std::size_t j = i + 1; j < lines.size(); ++j) EXPECT_NE(lines[i], lines[j]);
}

TEST(CanConfig, TheNodeNameIsCopiedAtConstruction) {
  CarActuationConfig cfg;
  std::string name = "org.example.short";
  cfg.node_name = name.c_str();
  Rig rig(cfg);
  name.assign("xxxxxxxxxxxxxxxxx");  // the caller's buffer changes afterwards
  rig.bus->inject(getnodeinfo_request(10, cfg.node_id, 2));
  rig.poll_once();
  const Reassembled r = reassemble(rig.sent_with_id(response_id(24, 10, cfg.node_id)), 2, vector_signature());
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(parse_node_info(r.payload).name, "org.example.short");
}

}  // namespace
