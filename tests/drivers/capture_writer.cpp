// Writes the capture samples that the independent peers check (tests/drivers/peers):
//   offboard.tlog (+ .expected.json)  MAVLink through a SerialTap: first one frame of every
//                                     message with chosen field values, then a whole offboard
//                                     session against the simulated PX4, both directions
//   car.log (+ .expected.txt)         candump -L of the car's CAN traffic through a CanTap
// The expectations come from the values the test chose and from what the bus double
// recorded, never from the formatter. Output folder: $CELLA_CAPTURE_DIR.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cella/drivers/capture.hpp"
#include "cella/drivers/car_actuation.hpp"
#include "cella/port/capture_tap.hpp"
#include "sim_px4.hpp"
#include "test_doubles.hpp"

namespace {

using namespace cella::drivers;
namespace mav = cella::drivers::mavlink;
using cella::port::Micros;

std::string out_dir() {
  const char* d = std::getenv("CELLA_CAPTURE_DIR");
  return d ? d : ".";
}

class FileSink final : public RecordSink {
 public:
  explicit FileSink(const std::string& path) : f_(std::fopen(path.c_str(), "wb")) {}
  ~FileSink() {
    if (f_) std::fclose(f_);
  }
  void write_record(const std::uint8_t* data, std::size_t n) override {
    if (f_) std::fwrite(data, 1, n, f_);
    ++records;
  }
  bool ok() const { return f_ != nullptr; }
  std::size_t records = 0;

 private:
  std::FILE* f_;
};

// JSON text for a float32 that parses back to the same float ("NaN" for NaN).
std::string jf(float v) {
  if (std::isnan(v)) return "\"NaN\"";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
  return b;
}
std::string jarr(const float* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? "," : "") + jf(v[i]);
  return s + "]";
}

TEST(Captures, WriteTlogOfEveryMessageAndAnOffboardSession) {
  cella::test::ByteChannel<> up, down;
  cella::test::SerialEnd link_end(down, up), ap_end(up, down);
  cella::test::ManualClock clock;
  clock.now = 1700000000000000ull;  // 2023-11-14, as a real log would be stamped
  FileSink file(out_dir() + "/offboard.tlog");
  ASSERT_TRUE(file.ok());
  TlogRecorder recorder(file);
  cella::port::SerialTap tap(link_end, clock, recorder);

  std::vector<std::string> expected;  // {"msgid":..,"t_us":..,"fields":{...}}
  std::uint8_t buf[mav::kMaxFrameLen];
  mav::FrameHeader h;
  auto put = [&](std::size_t n, std::uint32_t msgid, const std::string& fields) {
    ASSERT_GT(n, 0u);
    ASSERT_EQ(tap.write(buf, n).bytes, n);
    expected.push_back("{\"msgid\":" + std::to_string(msgid) + ",\"t_us\":\"" + std::to_string(clock.now) +
                       "\",\"fields\":{" + fields + "}}");
    clock.now += 1000;
    ++h.seq;
  };

  mav::Heartbeat hb;
  hb.type = 18, hb.autopilot = 8, hb.system_status = 4, hb.custom_mode = 0x00060000u, hb.base_mode = 0x9D;
  put(mav::encode_message(h, hb, buf, sizeof buf), 0,
      "\"type\":18,\"autopilot\":8,\"system_status\":4,\"custom_mode\":393216,\"base_mode\":157,\"mavlink_"
      "version\":3");

  mav::SetMode sm;
  sm.target_system = 1, sm.base_mode = 1, sm.custom_mode = 0x00060000u;
  put(mav::encode_message(h, sm, buf, sizeof buf), 11,
      "\"target_system\":1,\"base_mode\":1,\"custom_mode\":393216");

  mav::LocalPositionNed lp;
  lp.time_boot_ms = 4242, lp.x = 1.1f, lp.y = -2.2f, lp.z = -3.3f, lp.vx = 0.1f, lp.vy = -0.2f, lp.vz = 0.3f;
  put(mav::encode_message(h, lp, buf, sizeof buf), 32,
      "\"time_boot_ms\":4242,\"x\":" + jf(lp.x) + ",\"y\":" + jf(lp.y) + ",\"z\":" + jf(lp.z) +
          ",\"vx\":" + jf(lp.vx) + ",\"vy\":" + jf(lp.vy) + ",\"vz\":" + jf(lp.vz));

  mav::CommandLong cl;  // confirmation 0: truncated to 32 bytes on the wire
  cl.command = 176, cl.target_system = 1, cl.target_component = 1, cl.param[0] = 1.0f, cl.param[1] = 6.0f;
  cl.param[6] = -7.5f;
  put(mav::encode_message(h, cl, buf, sizeof buf), 76,
      "\"command\":176,\"target_system\":1,\"target_component\":1,\"confirmation\":0,\"param1\":1,\"param2\":"
      "6,"
      "\"param3\":0,\"param7\":-7.5");

  mav::CommandAck ack;  // extensions zero: truncated to 2 bytes
  ack.command = 400;
  put(mav::encode_message(h, ack, buf, sizeof buf), 77, "\"command\":400,\"result\":0,\"target_system\":0");

  mav::SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 123456, sp.target_system = 1, sp.target_component = 1, sp.type_mask = 0x09F8;
  sp.x = 1.5f, sp.y = -2.25f, sp.z = -3.0f, sp.yaw = 0.7853982f;
  put(mav::encode_message(h, sp, buf, sizeof buf), 84,
      "\"time_boot_ms\":123456,\"target_system\":1,\"target_component\":1,\"coordinate_frame\":1,\"type_"
      "mask\":2552,"
      "\"x\":1.5,\"y\":-2.25,\"z\":-3,\"yaw\":" +
          jf(sp.yaw) + ",\"vx\":0");

  mav::PositionTargetLocalNed pt;
  pt.time_boot_ms = 99, pt.type_mask = 0x05C7, pt.vx = 0.75f, pt.vy = -0.5f, pt.yaw_rate = 0.125f;
  put(mav::encode_message(h, pt, buf, sizeof buf), 85,
      "\"time_boot_ms\":99,\"type_mask\":1479,\"vx\":0.75,\"vy\":-0.5,\"yaw_rate\":0.125,\"coordinate_"
      "frame\":1");

  mav::ObstacleDistance od;
  od.time_usec = 5000000123ull, od.min_distance = 20, od.max_distance = 1200, od.increment_f = 2.5f;
  od.angle_offset = -45.0f, od.frame = 12;
  std::string dist = "[";
  for (std::size_t i = 0; i < 72; ++i) {
    od.distances[i] = static_cast<std::uint16_t>(i < 36 ? 100 + 7 * i : 65535);
    dist += (i ? "," : "") + std::to_string(od.distances[i]);
  }
  put(mav::encode_message(h, od, buf, sizeof buf), 330,
      "\"time_usec\":\"5000000123\",\"distances\":" + dist +
          "],\"min_distance\":20,\"max_distance\":1200,\"increment_f\":2.5,\"angle_offset\":-45,\"frame\":"
          "12");

  mav::Odometry odo;
  odo.time_usec = 1234567890123ull, odo.frame_id = 1, odo.child_frame_id = 12;
  odo.x = 0.5f, odo.y = -1.5f, odo.z = -0.25f;
  odo.q[0] = 0.9238795f, odo.q[3] = 0.3826834f;
  odo.vx = 0.25f, odo.yawspeed = 0.0625f;
  odo.pose_covariance[0] = std::nanf("");
  odo.velocity_covariance[0] = std::nanf("");
  odo.velocity_covariance[20] = 0.01f;
  odo.reset_counter = 3, odo.estimator_type = 3, odo.quality = -1;
  put(mav::encode_message(h, odo, buf, sizeof buf), 331,
      "\"time_usec\":\"1234567890123\",\"frame_id\":1,\"child_frame_id\":12,\"x\":0.5,\"y\":-1.5,\"z\":-0.25,"
      "\"q\":" +
          jarr(odo.q, 4) + ",\"vx\":0.25,\"yawspeed\":0.0625,\"pose_covariance\":" +
          jarr(odo.pose_covariance, 21) + ",\"velocity_covariance\":" + jarr(odo.velocity_covariance, 21) +
          ",\"reset_counter\":3,\"estimator_type\":3,\"quality\":-1");
  mav::Attitude att;
  att.time_boot_ms = 777, att.roll = 0.125f, att.pitch = -0.25f, att.yaw = 2.5f, att.yawspeed = -0.5f;
  put(mav::encode_message(h, att, buf, sizeof buf), 30,
      "\"time_boot_ms\":777,\"roll\":0.125,\"pitch\":-0.25,\"yaw\":2.5,\"rollspeed\":0,\"yawspeed\":-0.5");

  mav::Timesync ts;  // the answer to a request: int64 both ways (base fields only)
  ts.tc1 = 1234567890123456789ll, ts.ts1 = -42;
  put(mav::encode_message(h, ts, buf, sizeof buf), 111, "\"tc1\":\"1234567890123456789\",\"ts1\":\"-42\"");

  mav::Statustext st;
  st.severity = 3;
  std::snprintf(st.text, sizeof st.text, "%s", "PreArm: Need Position Estimate");
  put(mav::encode_message(h, st, buf, sizeof buf), 253,
      "\"severity\":3,\"text\":\"PreArm: Need Position Estimate\"");
  // The mission protocol, the origin and home, and a positional command.
  mav::MissionCurrent mc;
  mc.seq = 3, mc.total = 7, mc.mission_state = mav::kMissionStateActive, mc.mission_mode = 1;
  put(mav::encode_message(h, mc, buf, sizeof buf), 42,
      "\"seq\":3,\"total\":7,\"mission_state\":3,\"mission_mode\":1");
  mav::MissionRequestList mrl;
  mrl.target_system = 1, mrl.target_component = 1;
  put(mav::encode_message(h, mrl, buf, sizeof buf), 43,
      "\"target_system\":1,\"target_component\":1,\"mission_type\":0");
  mav::MissionCount mcount;
  mcount.count = 12, mcount.target_system = 1, mcount.target_component = 191, mcount.opaque_id = 0xCAFE;
  put(mav::encode_message(h, mcount, buf, sizeof buf), 44,
      "\"count\":12,\"target_system\":1,\"target_component\":191,\"opaque_id\":51966");
  mav::MissionItemReached reached;
  reached.seq = 513;
  put(mav::encode_message(h, reached, buf, sizeof buf), 46, "\"seq\":513");
  mav::MissionAck mack;
  mack.target_system = 1, mack.target_component = 1, mack.type = 4;
  put(mav::encode_message(h, mack, buf, sizeof buf), 47,
      "\"target_system\":1,\"target_component\":1,\"type\":4");
  mav::GpsGlobalOrigin origin;
  origin.latitude = 473977420, origin.longitude = -85455940, origin.altitude = 488123;
  origin.time_usec = 987654321ull;
  put(mav::encode_message(h, origin, buf, sizeof buf), 49,
      "\"latitude\":473977420,\"longitude\":-85455940,\"altitude\":488123,\"time_usec\":\"987654321\"");
  mav::MissionRequestInt mri;
  mri.seq = 2, mri.target_system = 1, mri.target_component = 1;
  put(mav::encode_message(h, mri, buf, sizeof buf), 51,
      "\"seq\":2,\"target_system\":1,\"target_component\":1");
  mav::MissionItemInt item;
  item.param1 = 0.5f, item.param4 = std::nanf(""), item.x = 15000, item.y = -22500, item.z = -3.0f;
  item.seq = 2, item.command = 16, item.target_system = 1, item.target_component = 191, item.frame = 1;
  item.current = 0, item.autocontinue = 1;
  put(mav::encode_message(h, item, buf, sizeof buf), 73,
      "\"param1\":0.5,\"param4\":\"NaN\",\"x\":15000,\"y\":-22500,\"z\":-3,\"seq\":2,\"command\":16,"
      "\"target_system\":1,\"target_component\":191,\"frame\":1,\"autocontinue\":1");
  mav::CommandInt ci;
  ci.param1 = -1.0f, ci.x = 473978420, ci.y = 85455940, ci.z = 12.5f, ci.command = 192;
  ci.target_system = 1, ci.target_component = 191, ci.frame = 6;
  put(mav::encode_message(h, ci, buf, sizeof buf), 75,
      "\"param1\":-1,\"x\":473978420,\"y\":85455940,\"z\":12.5,\"command\":192,\"target_system\":1,"
      "\"target_component\":191,\"frame\":6");
  mav::HomePosition home;
  home.latitude = 473977420, home.longitude = 85455940, home.altitude = 488000;
  home.x = 0.25f, home.y = -0.5f, home.z = -0.125f, home.approach_z = 1.0f, home.time_usec = 42ull;
  put(mav::encode_message(h, home, buf, sizeof buf), 242,
      "\"latitude\":473977420,\"longitude\":85455940,\"altitude\":488000,\"x\":0.25,\"y\":-0.5,"
      "\"z\":-0.125,\"q\":[1,0,0,0],\"approach_z\":1,\"time_usec\":\"42\"");
  const std::size_t explicit_records = expected.size();
  ASSERT_EQ(recorder.counters().records, explicit_records);

  // A whole offboard session through the same tap, both directions. The autopilot starts
  // fresh: what was written above is drained unread.
  std::uint8_t drain[4096];
  while (ap_end.read(drain, sizeof drain).bytes > 0) {
  }
  OffboardLink link(tap, clock, OffboardConfig{});
  cella::test::SimPx4 ap(ap_end, AutopilotProfile::Px4);
  SetpointEnu target;
  target.value = cella::Vec3(1.0f, 2.0f, 3.0f);  // ENU: east 1, north 2, up 3
  target.yaw = 0.0f;
  // Both sides in 10 ms steps for `duration_us`, the target offered every step.
  auto run_for = [&](Micros duration_us) {
    const Micros end = clock.now + duration_us;
    while (clock.now < end) {
      clock.now += 10000;
      ap.step(clock.now);
      link.set_setpoint(target);
      link.poll();
    }
  };
  link.engage();
  run_for(8000000);
  EXPECT_EQ(link.state(), LinkState::Active);
  // The mission's end: the stream stops and MAV_CMD_NAV_LAND goes out (land where it is).
  link.end_mission(cella::drivers::MissionEnd::Land);
  run_for(2000000);
  EXPECT_EQ(link.state(), LinkState::Standby);
  EXPECT_EQ(recorder.counters().oversize, 0u);
  const std::size_t total = recorder.counters().records;
  EXPECT_GT(total, explicit_records + 150);

  FILE* j = std::fopen((out_dir() + "/offboard.expected.json").c_str(), "w");
  ASSERT_NE(j, nullptr);
  std::fprintf(j, "{\"records\":%zu,\"explicit\":[\n", total);
  for (std::size_t i = 0; i < expected.size(); ++i)
    std::fprintf(j, "%s%s\n", expected[i].c_str(), i + 1 < expected.size() ? "," : "");
  // Every streamed setpoint is the ENU target in NED, and was addressed to the autopilot.
  std::fprintf(
      j, "],\"setpoint_ned\":{\"x\":2,\"y\":1,\"z\":-3,\"yaw\":%s,\"target_system\":1,\"type_mask\":2552},",
      jf(static_cast<float>(3.14159265358979323846 / 2.0)).c_str());  // east, in NED
  std::fprintf(j, "\"min_setpoints\":%zu,\"end_command\":%u}\n", ap.setpoint_times.size(),
               static_cast<unsigned>(mav::kCmdNavLand));
  std::fclose(j);
}

TEST(Captures, WriteCandumpOfTheCar) {
  auto bus = std::make_unique<cella::test::RecordingCanBus>();
  cella::test::ManualClock clock;
  clock.now = 1700000000000000ull;
  FileSink file(out_dir() + "/car.log");
  ASSERT_TRUE(file.ok());
  CandumpRecorder recorder(file, "can0");
  cella::port::CanTap tap(*bus, clock, recorder);

  // Telemetry arriving: VESC STATUS 1 of controller 1 and a 3-frame esc.Status.
  cella::port::CanFrame st;
  st.extended = true, st.id = 0x901, st.dlc = 8;
  const std::uint8_t d[8] = {0x00, 0x00, 0x2e, 0xe0, 0x00, 0x37, 0x01, 0xf4};
  std::copy(d, d + 8, st.data);
  bus->inject(st);
  dronecan::EscStatus es;
  es.voltage = 16.0f, es.rpm = 1234, es.esc_index = 0;
  std::uint8_t payload[16];
  dronecan::Publication pub{dronecan::TransferKind::Message, dronecan::EscStatus::kId,
                            dronecan::EscStatus::kSignature};
  cella::port::CanFrame frames[4];
  const std::size_t k = pub.encode(20, payload, es.encode(payload, sizeof payload), frames, 4);
  for (std::size_t i = 0; i < k; ++i) bus->inject(frames[i]);

  CarActuation car(tap, clock, CarActuationConfig{});
  for (int i = 0; i < 40; ++i) {
    car.command(0.5f, -0.25f);
    car.poll();
    clock.now += 5000;
  }
  // A standard-id frame, to cover the 3-digit id form.
  cella::port::CanFrame std_frame;
  std_frame.id = 0x123, std_frame.dlc = 2, std_frame.data[0] = 0xDE, std_frame.data[1] = 0xAD;
  ASSERT_EQ(tap.send(std_frame), cella::port::CanResult::Ok);
  EXPECT_EQ(car.counters().vesc_status_received, 1u);

  // Expected: every frame the bus took or delivered, as "<ext> <id hex> <data hex>".
  FILE* e = std::fopen((out_dir() + "/car.expected.txt").c_str(), "w");
  ASSERT_NE(e, nullptr);
  auto line = [&](const cella::port::CanFrame& f) {
    std::fprintf(e, "%d %X", f.extended ? 1 : 0, f.id);
    for (int i = 0; i < f.dlc; ++i) std::fprintf(e, " %02X", f.data[i]);
    std::fprintf(e, "\n");
  };
  for (std::size_t i = 0; i < bus->sent_count; ++i) line(bus->sent[i]);
  for (std::size_t i = 0; i < bus->rx_head; ++i) line(bus->rx[i]);
  std::fclose(e);
  EXPECT_EQ(recorder.counters().records, bus->sent_count + bus->rx_head);
  EXPECT_EQ(bus->rx_head, 4u);
}

}  // namespace
