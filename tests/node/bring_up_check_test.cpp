// `cella_node --check` (bring_up_check.hpp) in-process against simulated peers on a simulated
// serial link and CAN bus, on a virtual clock that steps the peers whenever the check sleeps:
//   - host_sim's PX4, healthy: status 0 and an ok line per finding; as system 2 while
//     [mavlink] system_id = 1: the mismatch line and status 2;
//   - the ArduPilot-like peer (tests/drivers/sim_ardupilot.hpp): healthy, then with the pose
//     stream refused or never answered, then against [mavlink] autopilot = px4: status 2 and
//     the line that says what to set;
//   - host_sim's ArduCopter (sim_ardupilot.hpp): healthy; as system 2 while [mavlink] system_id
//     = 1: the SYSID_THISMAV line; with its receive wire cut (it never hears the requests): the
//     streams never granted, status 2;
//   - a car on CAN whose simulated VESC (host_sim's SimCarCan) sends no status: "no VESC
//     status"; with status frames of the configured id: ok; of another id: "set vesc_id";
//   - a STATUSTEXT: a note line, status still 0;
//   - a rover while [vehicle] type = uav; an unsigned PX4 while [mavlink] signing_key is set;
//   - nothing, or noise, on the serial line: the no-HEARTBEAT lines.
// In every run the peer sees no mode change, no arming and no setpoint. The lines are the
// user interface, so their text is checked here as printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "../drivers/sim_ardupilot.hpp"
#include "bring_up_check.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/port/sim/sim_can_bus.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"
#include "cella/sim/sim_ardupilot.hpp"
#include "cella/sim/sim_car_can.hpp"
#include "cella/sim/sim_px4.hpp"

namespace {

using namespace cella;
using namespace cella::node;
namespace mav = cella::drivers::mavlink;

// A virtual clock whose sleep steps the simulated peers at the new time: the check's real
// time loop (run_bring_up_check) then runs against them as fast as the host allows.
class SteppedClock final : public port::Clock {
 public:
  port::Micros now_us() override { return clock_.now_us(); }
  void sleep_until_us(port::Micros deadline_us) override {
    clock_.sleep_until_us(deadline_us);
    if (step) step(clock_.now_us());
  }
  port::sim::VirtualClock& virtual_clock() { return clock_; }
  std::function<void(port::Micros)> step;

 private:
  port::sim::VirtualClock clock_{1000};
};

using SerialLink = port::sim::SimSerialLink<16384>;
using CanBus = port::sim::SimCanBus<2, 64>;

NodeConfig uav_config(AutopilotProfile autopilot) {
  NodeConfig c;
  c.mavlink_device = "/dev/ttyTEST";
  c.mavlink_baud = 921600;
  c.autopilot = autopilot;
  c.system_id = 1;
  c.goal_set = true;
  return c;
}

struct Outcome {
  int status = -1;
  std::string out;
};

Outcome run_check(const NodeConfig& c, SteppedClock& clock, port::SerialStream& serial, port::CanBus* can) {
  testing::internal::CaptureStderr();
  Outcome o;
  o.status = run_bring_up_check(c, serial, clock, can);
  o.out = testing::internal::GetCapturedStderr();
  return o;
}

#define EXPECT_LINE(outcome, text)                                                                \
  EXPECT_NE((outcome).out.find(text), std::string::npos) << "wanted: " << (text) << "\noutput:\n" \
                                                         << (outcome).out
// The number printed right after `prefix` (a rate), NaN when the line is missing.
double number_after(const Outcome& o, const std::string& prefix) {
  const std::size_t at = o.out.find(prefix);
  return at == std::string::npos ? std::nan("") : std::strtod(o.out.c_str() + at + prefix.size(), nullptr);
}

#define EXPECT_NO_LINE(outcome, text)                                                               \
  EXPECT_EQ((outcome).out.find(text), std::string::npos) << "unwanted: " << (text) << "\noutput:\n" \
                                                         << (outcome).out

// A hovering PX4 at (1, 2, 3) ENU on the far end of the link, holding `mission`.
Outcome check_px4(const NodeConfig& c, std::uint8_t px4_sysid, sim::SimPx4Counters& counters, bool& engaged,
                  const std::vector<drivers::mavlink::MissionItemInt>& mission = {}) {
  SteppedClock clock;
  auto link = std::make_unique<SerialLink>(clock.virtual_clock());
  sim::SimPx4 px4(link->b(), px4_sysid);
  px4.mission.items = mission;
  clock.step = [&](port::Micros now) { px4.poll(now, sim::Vec3d(1, 2, 3), sim::Vec3d::Zero(), 0.5); };
  const Outcome o = run_check(c, clock, link->a(), nullptr);
  counters = px4.counters();
  engaged = px4.offboard() || px4.armed();
  return o;
}

TEST(BringUpCheck, HealthyPx4PassesWithOkLinesAndIsNeverEngaged) {
  sim::SimPx4Counters px4{};
  bool engaged = true;
  const Outcome o = check_px4(uav_config(AutopilotProfile::Px4), 1, px4, engaged);
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_LINE(o, "cella_node: check: listening 5.0 s to /dev/ttyTEST; nothing is engaged");
  EXPECT_LINE(o, "check: ok: HEARTBEAT from PX4 (MAV_AUTOPILOT 12, MAV_TYPE 2), system 1: 5 in 5.0 s");
  EXPECT_LINE(o, "check: ok: autopilot PX4 matches [mavlink] autopilot = px4");
  EXPECT_LINE(o, "check: ok: autopilot system id 1 matches [mavlink] system_id");
  // 30 Hz, each frame sent at the first 5 ms step after it is due: 28.6 Hz.
  EXPECT_NEAR(number_after(o, "check: ok: pose: LOCAL_POSITION_NED at "), 29.0, 1.0) << o.out;
  EXPECT_NEAR(number_after(o, "check: ok: attitude: ATTITUDE at "), 29.0, 1.0) << o.out;
  EXPECT_LINE(o, "cella_node: check: passed");
  EXPECT_NO_LINE(o, "FAIL");
  // PX4 streams both by itself: no request, no mode change, no arming, no setpoint.
  EXPECT_FALSE(engaged);
  EXPECT_EQ(px4.setpoints, 0u);
  EXPECT_EQ(px4.commands, 0u);
  EXPECT_GE(px4.heartbeats_sent, 5u);
}

TEST(BringUpCheck, Px4OfAnotherSystemIdIsReported) {
  sim::SimPx4Counters px4{};
  bool engaged = true;
  const Outcome o = check_px4(uav_config(AutopilotProfile::Px4), 2, px4, engaged);
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_LINE(o, "check: ok: HEARTBEAT from PX4 (MAV_AUTOPILOT 12, MAV_TYPE 2), system 2");
  EXPECT_LINE(o,
              "check: FAIL: the autopilot is system 2 but [mavlink] system_id = 1 (cella_node takes the "
              "autopilot's system id): set system_id = 2, or the autopilot's MAV_SYS_ID to 1");
  EXPECT_LINE(o, "check: ok: pose: LOCAL_POSITION_NED at ");
  EXPECT_LINE(o, "cella_node: check: failed (1 finding)");
  EXPECT_FALSE(engaged);
  EXPECT_EQ(px4.setpoints, 0u);
}

// The ArduPilot-like peer, configured by `setup`, against `c`; `also` steps the CAN peers.
struct ArduRun {
  Outcome o;
  int setpoints = 0;
  bool asked_mode_or_arm = false;
  std::size_t interval_requests = 0;
};

ArduRun check_ardupilot(SteppedClock& clock, const NodeConfig& c, bool rover,
                        const std::function<void(test::SimArduPilot&)>& setup, port::CanBus* can = nullptr,
                        const std::function<void(port::Micros)>& also = {}) {
  auto link = std::make_unique<SerialLink>(clock.virtual_clock());
  test::SimArduPilot ap(link->b(), rover);
  if (setup) setup(ap);
  clock.step = [&](port::Micros now) {
    ap.step(now);
    if (also) also(now);
  };
  ArduRun r;
  r.o = run_check(c, clock, link->a(), can);
  r.setpoints = ap.setpoints;
  for (const mav::CommandLong& cmd : ap.commands) {
    if (cmd.command == mav::kCmdDoSetMode || cmd.command == mav::kCmdComponentArmDisarm)
      r.asked_mode_or_arm = true;
    if (cmd.command == mav::kCmdSetMessageInterval) ++r.interval_requests;
  }
  return r;
}

TEST(BringUpCheck, HealthyArduPilotPassesAfterGrantingBothStreams) {
  SteppedClock clock;
  const ArduRun r = check_ardupilot(clock, uav_config(AutopilotProfile::ArduPilot), false, {});
  EXPECT_EQ(r.o.status, 0) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: HEARTBEAT from ArduPilot (MAV_AUTOPILOT 3, MAV_TYPE 2), system 1: 5 in 5.0 s");
  EXPECT_LINE(r.o, "check: ok: autopilot ArduPilot matches [mavlink] autopilot = ardupilot");
  EXPECT_LINE(r.o, "check: ok: pose: LOCAL_POSITION_NED at 20 Hz");  // the interval the link asks for
  EXPECT_LINE(r.o, "check: ok: attitude: ATTITUDE at 20 Hz");
  EXPECT_EQ(r.interval_requests, 2u);
  EXPECT_FALSE(r.asked_mode_or_arm);
  EXPECT_EQ(r.setpoints, 0);
}

TEST(BringUpCheck, WhatTheAutopilotSaysIsANoteThatDoesNotFail) {
  SteppedClock clock;
  test::SimArduPilot* peer = nullptr;
  bool said = false;
  const ArduRun r = check_ardupilot(
      clock, uav_config(AutopilotProfile::ArduPilot), false, [&](test::SimArduPilot& ap) { peer = &ap; },
      nullptr,
      [&](port::Micros now) {
        if (now >= 2000000 && !said) {
          peer->statustext(4, "PreArm: Compass not calibrated");  // MAV_SEVERITY_WARNING
          said = true;
        }
      });
  EXPECT_EQ(r.o.status, 0) << r.o.out;
  EXPECT_LINE(r.o, "check: note: autopilot says (severity 4): PreArm: Compass not calibrated\n");
  EXPECT_LINE(r.o, "cella_node: check: passed");
}

TEST(BringUpCheck, ArduPilotNeverAnsweringTheStreamRequestFails) {
  SteppedClock clock;
  const ArduRun r = check_ardupilot(clock, uav_config(AutopilotProfile::ArduPilot), false,
                                    [](test::SimArduPilot& ap) { ap.ignore_interval_requests = true; });
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: HEARTBEAT from ArduPilot");
  // The link retries every second: the fifth request's ack timeout ends past the window.
  EXPECT_LINE(r.o,
              "check: FAIL: no pose in 5.0 s: LOCAL_POSITION_NED never came and its stream was never "
              "granted (5 SET_MESSAGE_INTERVAL, none answered); on ArduPilot set SRn_POSITION > 0 for "
              "this port and check the EKF has an origin");
  EXPECT_LINE(r.o,
              "check: FAIL: no attitude in 5.0 s: ATTITUDE never came and its stream was never granted "
              "(5 SET_MESSAGE_INTERVAL, none answered); on ArduPilot set SRn_EXTRA1 > 0 for this port");
  EXPECT_LINE(r.o, "cella_node: check: failed (2 findings)");
  EXPECT_EQ(r.interval_requests, 5u);
  EXPECT_FALSE(r.asked_mode_or_arm);
  EXPECT_EQ(r.setpoints, 0);
}

TEST(BringUpCheck, ArduPilotRefusingThePoseStreamFails) {
  SteppedClock clock;
  const ArduRun r =
      check_ardupilot(clock, uav_config(AutopilotProfile::ArduPilot), false,
                      [](test::SimArduPilot& ap) { ap.refuse_message = mav::LocalPositionNed::kId; });
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o,
              "check: FAIL: no pose in 5.0 s: the autopilot refused the LOCAL_POSITION_NED stream "
              "(SET_MESSAGE_INTERVAL: FAILED); on ArduPilot set SRn_POSITION > 0");
  EXPECT_LINE(r.o, "check: ok: attitude: ATTITUDE at 20 Hz");
  EXPECT_LINE(r.o, "cella_node: check: failed (1 finding)");
}

TEST(BringUpCheck, ArduPilotWhilePx4IsConfiguredFails) {
  SteppedClock clock;
  const ArduRun r = check_ardupilot(clock, uav_config(AutopilotProfile::Px4), false, {});
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o,
              "check: FAIL: the autopilot is ArduPilot (MAV_AUTOPILOT 3) but [mavlink] autopilot = px4: "
              "set autopilot = ardupilot");
}

TEST(BringUpCheck, RoverWhileUavIsConfiguredFails) {
  SteppedClock clock;
  const ArduRun r = check_ardupilot(clock, uav_config(AutopilotProfile::ArduPilot), true, {});
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o,
              "check: FAIL: the autopilot is a ground vehicle (MAV_TYPE 10) but [vehicle] type = uav: set "
              "type = car, or use the vehicle's copter / plane firmware\n");
}

TEST(BringUpCheck, UnsignedAutopilotWhileSigningIsConfiguredFails) {
  NodeConfig c = uav_config(AutopilotProfile::Px4);
  c.signing_key = drivers::MavlinkSigningKey{};
  c.signing_key->bytes[0] = 0x42;
  sim::SimPx4Counters px4{};
  bool engaged = true;
  const Outcome o = check_px4(c, 1, px4, engaged);
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_LINE(o, "check: FAIL: no HEARTBEAT from the autopilot in 5.0 s: MAVLink signing dropped ");
  EXPECT_LINE(o,
              " unsigned, 0 with a bad signature, 0 replayed or too old): give the autopilot the same "
              "[mavlink] signing_key, or leave the key out here\n");
  EXPECT_FALSE(engaged);
}

// VESC STATUS 1 (comm_can.c: extended id = packet 9 << 8 | controller id; ERPM int32, current
// x10 int16, duty x1000 int16, big-endian).
port::CanFrame vesc_status1(std::uint8_t controller_id) {
  port::CanFrame f;
  f.extended = true;
  f.id = (9u << 8) | controller_id;
  f.dlc = 8;
  return f;  // a motor at rest: every field 0
}

NodeConfig car_config() {
  NodeConfig c = uav_config(AutopilotProfile::ArduPilot);
  c.vehicle = VehicleType::Car;
  c.can_interface = "can0";
  c.vesc_id = 1;
  return c;
}

TEST(BringUpCheck, CarWhoseVescSendsNoStatusFails) {
  SteppedClock clock;
  auto bus = std::make_unique<CanBus>(clock.virtual_clock());
  sim::SimCarCan actuators(bus->node(1), sim::CarConfig{}, 20000.0, 0.3);
  const ArduRun r = check_ardupilot(clock, car_config(), true, {}, &bus->node(0),
                                    [&](port::Micros now) { actuators.poll(now); });
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: HEARTBEAT from ArduPilot (MAV_AUTOPILOT 3, MAV_TYPE 10)");
  EXPECT_LINE(r.o, "check: ok: pose: LOCAL_POSITION_NED at 20 Hz");
  EXPECT_LINE(r.o,
              "check: FAIL: no VESC status from controller 1 in 5.0 s (0 CAN frames received): turn its "
              "CAN status messages on (VESC Tool: App Settings > General > CAN Status Message Mode, "
              "STATUS 1), and check [can] vesc_id and the bus bitrate\n");
  EXPECT_LINE(r.o, "cella_node: check: failed (1 finding)");
  // Never commanded: the VESC got only neutral drive.
  EXPECT_GT(actuators.counters().vesc_commands, 0u);
  EXPECT_EQ(actuators.command().speed, 0.0);
  EXPECT_FALSE(r.asked_mode_or_arm);
  EXPECT_EQ(r.setpoints, 0);
}

// A car whose VESC sends STATUS 1 at 50 Hz as controller `sender_id`.
ArduRun check_car_with_vesc(std::uint8_t sender_id) {
  SteppedClock clock;
  auto bus = std::make_unique<CanBus>(clock.virtual_clock());
  port::Micros next_status = 0;
  port::CanBus& vesc = bus->node(1);
  return check_ardupilot(clock, car_config(), true, {}, &bus->node(0), [&](port::Micros now) {
    port::CanFrame in;
    while (vesc.receive(in) == port::CanResult::Ok) {
    }
    if (now >= next_status) {
      vesc.send(vesc_status1(sender_id));
      next_status = now + 20000;
    }
  });
}

TEST(BringUpCheck, CarWithVescStatusPasses) {
  const ArduRun r = check_car_with_vesc(1);
  EXPECT_EQ(r.o.status, 0) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: VESC 1 status: ");
  EXPECT_LINE(r.o, "cella_node: check: listening 5.0 s to /dev/ttyTEST and CAN can0; nothing is engaged");
}

TEST(BringUpCheck, CarWithVescOfAnotherIdSaysWhichIdToSet) {
  const ArduRun r = check_car_with_vesc(7);
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o,
              "check: FAIL: no VESC status from controller 1, but from controller 7: set [can] vesc_id = 7");
}

TEST(BringUpCheck, SilentSerialLineHasNoHeartbeat) {
  SteppedClock clock;
  auto link = std::make_unique<SerialLink>(clock.virtual_clock());
  std::uint8_t sink[4096];
  clock.step = [&](port::Micros) { link->b().read(sink, sizeof sink); };
  const Outcome o = run_check(uav_config(AutopilotProfile::Px4), clock, link->a(), nullptr);
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_LINE(
      o,
      "check: FAIL: no HEARTBEAT from the autopilot in 5.0 s: nothing received on /dev/ttyTEST at "
      "921600 baud; check [mavlink] device, the wiring (its TX to our RX) and the port's MAVLink (PX4: "
      "MAV_n_CONFIG; ArduPilot: SERIALn_PROTOCOL = 2)\n");
  EXPECT_LINE(o, "cella_node: check: failed (1 finding)");
  EXPECT_NO_LINE(o, "pose");  // one cause, one line
}

TEST(BringUpCheck, NoiseOnTheSerialLineSaysCheckTheBaud) {
  SteppedClock clock;
  auto link = std::make_unique<SerialLink>(clock.virtual_clock());
  std::uint8_t sink[4096];
  const std::uint8_t noise[16] = {0x55, 0x12, 0x80, 0x3C, 0x55, 0x00, 0xF0, 0x0F,
                                  0x55, 0x12, 0x80, 0x3C, 0x55, 0x00, 0xF0, 0x0F};
  clock.step = [&](port::Micros) {
    link->b().read(sink, sizeof sink);
    link->b().write(noise, sizeof noise);  // what MAVLink at another baud rate looks like
  };
  const Outcome o = run_check(uav_config(AutopilotProfile::Px4), clock, link->a(), nullptr);
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_LINE(o,
              "bytes but no MAVLink 2 frame on /dev/ttyTEST; check [mavlink] baud = 921600 against the "
              "port's rate (PX4: SER_*_BAUD; ArduPilot: SERIALn_BAUD, SERIALn_PROTOCOL = 2)\n");
}

// --- host_sim's ArduCopter personality ----------------------------------------------------

// The autopilot's end of the serial line with its receive wire cut: it sends, never hears.
class DeafEnd final : public port::SerialStream {
 public:
  explicit DeafEnd(port::SerialStream& s) : s_(s) {}
  port::SerialIo read(std::uint8_t* buf, std::size_t n) override {
    while (s_.read(buf, n).bytes != 0) {  // what arrives is lost on the cut wire
    }
    return port::SerialIo{};
  }
  port::SerialIo write(const std::uint8_t* buf, std::size_t n) override { return s_.write(buf, n); }
  port::SerialCounters counters() const override { return s_.counters(); }

 private:
  port::SerialStream& s_;
};

struct CopterRun {
  Outcome o;
  sim::SimArduPilotCounters counters{};
  bool armed = false;
  std::uint32_t mode = 0;
};

// A landed ArduCopter (system `sysid`) at the origin; `deaf`: it never hears the check.
CopterRun check_copter(const NodeConfig& c, std::uint8_t sysid, bool deaf) {
  SteppedClock clock;
  auto link = std::make_unique<SerialLink>(clock.virtual_clock());
  DeafEnd deaf_end(link->b());
  port::SerialStream& end = deaf ? static_cast<port::SerialStream&>(deaf_end) : link->b();
  sim::SimArduPilot ap(end, sim::SimArduPilot::Frame::Copter, sim::UavConfig{}, sim::CarConfig{}, sysid);
  ap.start_landed();
  clock.step = [&](port::Micros now) { ap.poll(now, sim::Vec3d::Zero(), sim::Vec3d::Zero(), 0.0); };
  CopterRun r;
  r.o = run_check(c, clock, link->a(), nullptr);
  r.counters = ap.counters();
  r.armed = ap.armed();
  r.mode = ap.mode();
  return r;
}

TEST(BringUpCheck, ArduCopterPersonalityPasses) {
  const CopterRun r = check_copter(uav_config(AutopilotProfile::ArduPilot), 1, false);
  EXPECT_EQ(r.o.status, 0) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: HEARTBEAT from ArduPilot (MAV_AUTOPILOT 3, MAV_TYPE 2), system 1");
  EXPECT_LINE(r.o, "check: ok: pose: LOCAL_POSITION_NED at 20 Hz");
  EXPECT_LINE(r.o, "check: ok: attitude: ATTITUDE at 20 Hz");
  EXPECT_EQ(r.counters.setpoints, 0u);
  EXPECT_FALSE(r.armed);
  EXPECT_EQ(r.mode, sim::SimArduPilot::kCopterStabilize) << "the check changes no mode";
}

TEST(BringUpCheck, ArduCopterOfAnotherSystemIdIsReported) {
  const CopterRun r = check_copter(uav_config(AutopilotProfile::ArduPilot), 2, false);
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: HEARTBEAT from ArduPilot (MAV_AUTOPILOT 3, MAV_TYPE 2), system 2");
  EXPECT_LINE(r.o,
              "check: FAIL: the autopilot is system 2 but [mavlink] system_id = 1 (cella_node takes the "
              "autopilot's system id): set system_id = 2, or the autopilot's SYSID_THISMAV to 1");
  EXPECT_LINE(r.o, "cella_node: check: failed (1 finding)");
  EXPECT_EQ(r.counters.setpoints, 0u);
  EXPECT_FALSE(r.armed);
}

TEST(BringUpCheck, ArduCopterThatNeverHearsTheStreamRequestsFails) {
  const CopterRun r = check_copter(uav_config(AutopilotProfile::ArduPilot), 1, true);
  EXPECT_EQ(r.o.status, 2) << r.o.out;
  EXPECT_LINE(r.o, "check: ok: HEARTBEAT from ArduPilot");
  EXPECT_LINE(r.o,
              "check: FAIL: no pose in 5.0 s: LOCAL_POSITION_NED never came and its stream was never "
              "granted (5 SET_MESSAGE_INTERVAL, none answered)");
  EXPECT_LINE(r.o, "check: FAIL: no attitude in 5.0 s: ATTITUDE never came and its stream was never granted");
  EXPECT_LINE(r.o, "cella_node: check: failed (2 findings)");
  EXPECT_EQ(r.counters.commands, 0u);
}

// [mission] source = autopilot: the check downloads the autopilot's mission as cella_node
// would and says what it holds, or why it cannot be flown; it still engages nothing.
TEST(BringUpCheck, TheAutopilotsMissionIsReported) {
  NodeConfig c = uav_config(AutopilotProfile::Px4);
  c.mission_source = NodeConfig::MissionSource::Autopilot;
  sim::SimPx4Counters counters;
  bool engaged = true;
  auto items = sim::SimMission::local_ned_waypoints({Vec3(1, 2, 3), Vec3(4, 5, 3)});
  drivers::mavlink::MissionItemInt land;
  land.command = drivers::mavlink::kCmdNavLand;
  land.frame = drivers::mavlink::kFrameLocalNed;
  items.push_back(land);
  const Outcome ok = check_px4(c, 1, counters, engaged, items);
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_LINE(ok, "check: ok: the autopilot's mission: 2 waypoints of 3 items, then land (its NAV_LAND)");
  EXPECT_FALSE(engaged);
  EXPECT_EQ(counters.setpoints, 0u);

  const Outcome empty = check_px4(c, 1, counters, engaged);
  EXPECT_EQ(empty.status, 2) << empty.out;
  EXPECT_LINE(empty, "check: FAIL: the autopilot's mission cannot be flown: no NAV_WAYPOINT in the mission");

  c.mission_source = NodeConfig::MissionSource::Config;  // not asked for: not downloaded
  const Outcome config = check_px4(c, 1, counters, engaged, items);
  EXPECT_EQ(config.status, 0) << config.out;
  EXPECT_NO_LINE(config, "the autopilot's mission");
}

}  // namespace
