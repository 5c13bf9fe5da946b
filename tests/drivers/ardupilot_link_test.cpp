// The offboard link against an ArduPilot-like autopilot (sim_ardupilot.hpp) that streams
// nothing until asked: the link must ask with SET_MESSAGE_INTERVAL, reach Active with the
// pose and the yaw from ATTITUDE, report the autopilot's words (STATUSTEXT, COMMAND_ACK,
// refused streams), answer TIMESYNC and stamp poses in its own clock; a car must be sent what
// Rover's GUIDED turns into "drive backwards" and "stand still".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/drivers/vehicle_output.hpp"
#include "sim_ardupilot.hpp"
#include "test_doubles.hpp"

namespace {

using namespace cella::drivers;
namespace mav = cella::drivers::mavlink;
using cella::Vec3;
using cella::port::Micros;
using cella::test::SimArduPilot;
using RoverKind = SimArduPilot::RoverTarget::Kind;

constexpr float kPi = 3.14159265f;

struct Rig {
  cella::test::ByteChannel<> up, down;  // up: link -> autopilot
  cella::test::SerialEnd link_end{down, up}, ap_end{up, down};
  cella::test::ManualClock clock;
  std::unique_ptr<OffboardLink> link;
  std::unique_ptr<SimArduPilot> ap;
  std::vector<LinkEvent> events;

  Rig(OffboardConfig cfg, bool rover) {
    link = std::make_unique<OffboardLink>(link_end, clock, cfg);
    ap = std::make_unique<SimArduPilot>(ap_end, rover);
  }
  // 10 ms steps; the link's calls (poll, next_event) are allocation-guarded.
  void run_until(Micros end) {
    events.reserve(64);
    while (clock.now < end) {
      clock.now += 10000;
      ap->step(clock.now);
      LinkEvent e;
      bool got = true;
      while (got) {
        {
          cella::test::AllocationGuard guard("OffboardLink::poll/next_event");
          link->poll();
          got = link->next_event(e);
        }
        if (got) events.push_back(e);
      }
    }
  }
  std::vector<const mav::CommandLong*> interval_requests(std::uint32_t msgid) const {
    std::vector<const mav::CommandLong*> out;
    for (const auto& c : ap->commands)
      if (c.command == mav::kCmdSetMessageInterval && static_cast<std::uint32_t>(c.param[0]) == msgid)
        out.push_back(&c);
    return out;
  }
};

TEST(ArduPilotLink, AsksForTheStreamsAndReachesActiveWithYaw) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  Rig rig(cfg, false);
  rig.ap->roll = 0.1f, rig.ap->pitch = 0.2f, rig.ap->yaw_ned = 1.0f;
  rig.link->engage();
  rig.run_until(8000000);

  // Both streams asked for once, at 50 000 us (MAV_CMD_SET_MESSAGE_INTERVAL: param1 message
  // id, param2 interval in us), before the mode: without them no pose, no stream, no GUIDED.
  const auto lp = rig.interval_requests(32), att = rig.interval_requests(30);
  ASSERT_EQ(lp.size(), 1u);
  ASSERT_EQ(att.size(), 1u);
  EXPECT_EQ(lp[0]->param[1], 50000.0f);
  EXPECT_EQ(lp[0]->target_system, 1u);
  EXPECT_EQ(lp[0]->target_component, 1u);
  EXPECT_EQ(rig.ap->commands[0].command, mav::kCmdSetMessageInterval);
  EXPECT_EQ(rig.link->counters().stream_requests_accepted, 2u);
  EXPECT_EQ(rig.link->autopilot_kind(), 3u);

  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_EQ(rig.ap->custom_mode, 4u);  // GUIDED
  EXPECT_TRUE(rig.ap->armed);
  const VehiclePose& p = rig.link->pose();
  ASSERT_TRUE(p.valid);
  EXPECT_FLOAT_EQ(p.position.x(), 1.0f);  // 1 m east (NED y)
  EXPECT_FLOAT_EQ(p.position.y(), 2.0f);
  ASSERT_TRUE(p.has_yaw);
  ASSERT_TRUE(p.has_attitude);
  // ATTITUDE yaw is clockwise from north: ENU yaw = pi/2 - yaw.
  EXPECT_NEAR(p.yaw, kPi / 2 - 1.0f, 1e-5f);
  // Euler 3-2-1: the nose in NED is (cos p cos y, cos p sin y, -sin p); in ENU (E, N, U).
  const Vec3 nose = rotate(p.attitude, Vec3(1, 0, 0));
  EXPECT_NEAR(nose.x(), std::cos(0.2f) * std::sin(1.0f), 1e-5f);
  EXPECT_NEAR(nose.y(), std::cos(0.2f) * std::cos(1.0f), 1e-5f);
  EXPECT_NEAR(nose.z(), std::sin(0.2f), 1e-5f);
}

TEST(ArduPilotLink, EventsCarryTheAutopilotsWords) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  Rig rig(cfg, false);
  rig.link->engage();
  rig.run_until(8000000);
  ASSERT_EQ(rig.link->state(), LinkState::Active);
  int texts = 0, arm_failed = 0, arm_ok = 0, interval_ok = 0, mode_ok = 0;
  for (const auto& e : rig.events) {
    if (e.kind == LinkEvent::Kind::StatusText) {
      ++texts;
      EXPECT_STREQ(e.text, "PreArm: Need Position Estimate");
      EXPECT_EQ(e.severity, 2u);
    } else if (e.kind == LinkEvent::Kind::CommandAck) {
      arm_failed += e.command == 400 && e.result == 4 ? 1 : 0;
      arm_ok += e.command == 400 && e.result == 0 ? 1 : 0;
      mode_ok += e.command == 176 && e.result == 0 ? 1 : 0;
      interval_ok += e.command == 511 && e.result == 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(texts, 1);
  EXPECT_EQ(arm_failed, 1);
  EXPECT_EQ(arm_ok, 1);
  EXPECT_EQ(mode_ok, 1);
  EXPECT_EQ(interval_ok, 2);
  EXPECT_STREQ(mav_result_name(4), "FAILED");
  EXPECT_EQ(rig.link->counters().events_dropped, 0u);
}

TEST(ArduPilotLink, AFullFiftyCharacterTextIsKeptWhole) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  Rig rig(cfg, false);
  rig.run_until(100000);
  const char* text = "0123456789abcdefghij0123456789ABCDEFGHIJ0123456789";  // 50, no NUL on the wire
  rig.ap->statustext(6, text);
  rig.run_until(rig.clock.now + 20000);
  const LinkEvent* found = nullptr;
  for (const auto& x : rig.events)
    if (x.kind == LinkEvent::Kind::StatusText) found = &x;
  ASSERT_NE(found, nullptr);
  const LinkEvent& e = *found;
  EXPECT_EQ(std::string(e.text), std::string(text));
  EXPECT_EQ(e.severity, 6u);
}

TEST(ArduPilotLink, ARefusedStreamIsReportedAndNotRetried) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  Rig rig(cfg, false);
  rig.ap->refuse_message = 30;  // ATTITUDE: answered FAILED
  rig.run_until(5000000);
  EXPECT_EQ(rig.interval_requests(30).size(), 1u);
  EXPECT_EQ(rig.link->counters().stream_requests_refused, 1u);
  int refused = 0;
  for (const auto& e : rig.events) {
    if (e.kind != LinkEvent::Kind::StreamRefused) continue;
    ++refused;
    EXPECT_EQ(e.message_id, 30u);
    EXPECT_EQ(e.result, 4u);  // MAV_RESULT_FAILED
  }
  EXPECT_EQ(refused, 1);
  EXPECT_TRUE(rig.link->pose().valid);
  EXPECT_FALSE(rig.link->pose().has_yaw);
}

TEST(ArduPilotLink, UnansweredStreamRequestsAreRetriedThenReported) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  cfg.ack_timeout_us = 300000;
  cfg.max_attempts = 3;
  Rig rig(cfg, false);
  rig.ap->ignore_interval_requests = true;
  rig.run_until(4000000);
  for (std::uint32_t id : {32u, 30u}) {
    const auto r = rig.interval_requests(id);
    ASSERT_EQ(r.size(), 3u) << id;
    for (std::size_t i = 0; i < r.size(); ++i) EXPECT_EQ(r[i]->confirmation, i);  // retransmissions say so
  }
  EXPECT_EQ(rig.link->counters().stream_request_timeouts, 6u);
  std::vector<std::uint16_t> unanswered;
  for (const auto& e : rig.events)
    if (e.kind == LinkEvent::Kind::StreamUnanswered) unanswered.push_back(e.message_id);
  EXPECT_EQ(unanswered, (std::vector<std::uint16_t>{32, 30}));
}

TEST(ArduPilotLink, AProfileThatDoesNotFitTheAutopilotIsReported) {
  OffboardConfig cfg;  // PX4 profile, ArduPilot answers
  Rig rig(cfg, false);
  rig.run_until(200000);
  ASSERT_FALSE(rig.events.empty());
  EXPECT_EQ(rig.events[0].kind, LinkEvent::Kind::AutopilotMismatch);
  EXPECT_EQ(rig.events[0].autopilot, 3u);
}

TEST(ArduPilotLink, TimesyncIsAnsweredAndPosesAreStampedInOurClock) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  Rig rig(cfg, false);
  rig.ap->pose_lag_us = 200000;  // each position is 200 ms old when it is sent
  rig.run_until(5000000);
  // Every request answered: ts1 echoed, tc1 = the link's clock (ns) when it read the request,
  // which is the tick the autopilot sent it (its clock minus boot_lead_us).
  ASSERT_GE(rig.ap->answers.size(), 8u);
  for (const auto& a : rig.ap->answers) {
    bool echoed = false;
    for (std::int64_t t : rig.ap->sent_ts1) echoed = echoed || t == a.ts1;
    EXPECT_TRUE(echoed);
    const std::int64_t sent_in_link_clock_ns = a.ts1 - rig.ap->boot_lead_us * 1000;
    EXPECT_EQ(a.tc1, sent_in_link_clock_ns);
    EXPECT_EQ(a.target_system, 1u);
    EXPECT_EQ(a.target_component, 1u);
  }
  EXPECT_EQ(rig.link->counters().timesync_answered, rig.ap->answers.size());
  // The link's own requests were answered on the autopilot's clock: offset = -boot_lead,
  // within half a round trip (one 10 ms step each way).
  EXPECT_GE(rig.ap->timesync_requests_answered, 4);
  ASSERT_TRUE(rig.link->time_synced());
  EXPECT_NEAR(static_cast<double>(rig.link->time_offset_us()), -7000000.0, 10000.0);
  // The pose carries its sample time, not its arrival.
  const VehiclePose& p = rig.link->pose();
  ASSERT_TRUE(p.valid);
  ASSERT_TRUE(p.stamp_synced);
  EXPECT_NEAR(static_cast<double>(p.received_us - p.stamp_us), 200000.0, 11000.0);
  EXPECT_GE(rig.link->pose_age_us(rig.clock.now), 190000u);
}

// A car on ArduRover: what Rover's handle_set_position_target_local_ned makes of each frame.
struct RoverRig : Rig {
  static OffboardConfig config() {
    OffboardConfig c;
    c.profile = AutopilotProfile::ArduRover;
    return c;
  }
  RoverRig() : Rig(config(), true) { ap->yaw_ned = 1.0f; }  // nose 57 deg east of north
  void drive(const cella::CarSetpoint& car, Micros for_us) {
    const Micros end = clock.now + for_us;
    while (clock.now < end) {
      const VehiclePose& p = link->pose();
      link->set_setpoint(rover_link_setpoint(car, p.has_yaw ? p.yaw : 0.0f));
      run_until(clock.now + 10000);
    }
  }
};

TEST(ArduRoverLink, EngagesWithStopsAndHoldsStillWithoutSteering) {
  RoverRig rig;
  rig.link->engage();  // no setpoint: the link streams stops
  rig.run_until(6000000);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_EQ(rig.ap->custom_mode, 15u);  // GUIDED
  EXPECT_TRUE(rig.ap->armed);
  EXPECT_GT(rig.ap->setpoints, 50);
  // Turn rate 0 and speed 0, not "heading 0 (north) at speed 0".
  EXPECT_EQ(rig.ap->rover_target.kind, RoverKind::TurnRateAndSpeed);
  EXPECT_EQ(rig.ap->rover_target.turn_rate_cds, 0.0f);
  EXPECT_EQ(rig.ap->rover_target.speed, 0.0f);
  // The navigator's own stop (speed 0) is the same.
  rig.drive(cella::CarSetpoint{0.0f, 0.3f}, 200000);
  EXPECT_EQ(rig.ap->rover_target.kind, RoverKind::TurnRateAndSpeed);
  EXPECT_EQ(rig.ap->rover_target.speed, 0.0f);
  EXPECT_EQ(rig.ap->rover_target.turn_rate_cds, 0.0f);
}

TEST(ArduRoverLink, ForwardAndReverseKeepTheNoseWhereTheCarPoints) {
  RoverRig rig;
  rig.link->engage();
  rig.run_until(6000000);
  ASSERT_EQ(rig.link->state(), LinkState::Active);
  ASSERT_TRUE(rig.link->pose().has_yaw);
  const float yaw_cd = 1.0f * 5729.578f;
  // Forward, steering 0.2 rad left: heading 0.2 rad anticlockwise (less in NED), speed +1.
  rig.drive(cella::CarSetpoint{1.0f, 0.2f}, 200000);
  EXPECT_EQ(rig.ap->rover_target.kind, RoverKind::HeadingAndSpeed);
  EXPECT_NEAR(rig.ap->rover_target.heading_cd, yaw_cd - 0.2f * 5729.578f, 5.0f);
  EXPECT_NEAR(rig.ap->rover_target.speed, 1.0f, 1e-4f);
  // Reverse straight: the same heading, negative speed (the car does not turn around).
  rig.drive(cella::CarSetpoint{-0.5f, 0.0f}, 200000);
  EXPECT_EQ(rig.ap->rover_target.kind, RoverKind::HeadingAndSpeed);
  EXPECT_NEAR(rig.ap->rover_target.heading_cd, yaw_cd, 5.0f);
  EXPECT_NEAR(rig.ap->rover_target.speed, -0.5f, 1e-4f);
  // Reverse steering: the nose goes to the setpoint's heading, still backwards.
  rig.drive(cella::CarSetpoint{-0.5f, 0.2f}, 200000);
  EXPECT_NEAR(rig.ap->rover_target.heading_cd, yaw_cd - 0.2f * 5729.578f, 5.0f);
  EXPECT_NEAR(rig.ap->rover_target.speed, -0.5f, 1e-4f);
  EXPECT_EQ(rig.ap->last_sp.coordinate_frame, mav::kFrameBodyNed);
}

// The end of a car's mission (Disarm): stops go out (turn rate 0, speed 0) while the car still
// moves, then the disarm, and nothing after it; a car that never comes to rest is disarmed
// after 5 s of stops.
TEST(ArduRoverLink, DisarmAtTheEndStopsTheCarFirst) {
  for (const bool comes_to_rest : {true, false}) {
    RoverRig rig;
    rig.link->engage();
    rig.run_until(6000000);
    ASSERT_EQ(rig.link->state(), LinkState::Active);
    rig.drive(cella::CarSetpoint{1.0f, 0.0f}, 200000);
    ASSERT_EQ(rig.ap->rover_target.kind, RoverKind::HeadingAndSpeed);
    const auto disarms = [&] {
      int n = 0;
      for (const auto& c : rig.ap->commands)
        if (c.command == mav::kCmdComponentArmDisarm && c.param[0] == 0.0f) ++n;
      return n;
    };
    const Micros ended = rig.clock.now;
    rig.link->end_mission(MissionEnd::Disarm);
    rig.run_until(ended + 1000000);  // the car still reports 0.5 m/s
    EXPECT_EQ(disarms(), 0);
    EXPECT_EQ(rig.link->state(), LinkState::Active);
    EXPECT_EQ(rig.ap->rover_target.kind, RoverKind::TurnRateAndSpeed);
    EXPECT_EQ(rig.ap->rover_target.speed, 0.0f);
    EXPECT_TRUE(rig.ap->armed);
    if (comes_to_rest) rig.ap->vx = 0.0f;
    rig.run_until(ended + (comes_to_rest ? 1500000 : 4900000));
    EXPECT_EQ(disarms(), comes_to_rest ? 1 : 0);
    rig.run_until(ended + 5300000);
    EXPECT_EQ(disarms(), 1);
    EXPECT_FALSE(rig.ap->armed);
    EXPECT_TRUE(rig.link->end_command_accepted());
    const int at_disarm = rig.ap->setpoints;
    rig.run_until(ended + 7000000);
    EXPECT_EQ(rig.ap->setpoints, at_disarm) << "no setpoint after the disarm";
  }
}

// Frames laid out by hand from common.xml (fields sorted by size, extensions last), so the
// field lists are checked against the definition, not against themselves. CRC_EXTRA is
// mavgen's (x25 over "NAME " and each base field's "type name " and array length):
// ATTITUDE 39, TIMESYNC 34, STATUSTEXT 83 (the same computation gives HEARTBEAT's 50).
std::vector<mav::Frame> parse(const std::uint8_t* wire, std::size_t n) {
  std::vector<mav::Frame> out;
  mav::Parser parser;
  parser.push(wire, n, [&](const mav::Frame& f, mav::ParseResult r) {
    if (r == mav::ParseResult::Frame) out.push_back(f);
  });
  return out;
}

void put_f32(std::uint8_t* p, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(u >> (8 * i));
}

TEST(MavlinkMessages, AttitudeTimesyncStatustextLayouts) {
  EXPECT_EQ(mav::find_message_info(30)->crc_extra, 39u);
  EXPECT_EQ(mav::find_message_info(111)->crc_extra, 34u);
  EXPECT_EQ(mav::find_message_info(253)->crc_extra, 83u);
  mav::FrameHeader h;
  h.sysid = 1, h.compid = 1;
  std::uint8_t wire[mav::kMaxFrameLen];
  {
    std::uint8_t pl[28] = {};
    pl[0] = 0x40, pl[1] = 0xE2, pl[2] = 0x01;  // time_boot_ms 123456
    put_f32(pl + 4, 0.1f), put_f32(pl + 8, -0.2f), put_f32(pl + 12, 1.5f), put_f32(pl + 24, 0.25f);
    const std::size_t n = mav::encode_frame(h, 30, pl, sizeof pl, wire, sizeof wire);
    const auto frames = parse(wire, n);
    ASSERT_EQ(frames.size(), 1u);
    mav::Attitude a;
    ASSERT_TRUE(mav::decode_message(frames[0], a));
    EXPECT_EQ(a.time_boot_ms, 123456u);
    EXPECT_EQ(a.roll, 0.1f);
    EXPECT_EQ(a.pitch, -0.2f);
    EXPECT_EQ(a.yaw, 1.5f);
    EXPECT_EQ(a.yawspeed, 0.25f);
  }
  {
    std::uint8_t pl[18] = {};
    pl[0] = 0x01, pl[7] = 0x80;                                // tc1 = INT64_MIN + 1
    pl[8] = 0x00, pl[9] = 0xCA, pl[10] = 0x9A, pl[11] = 0x3B;  // ts1 = 1e9
    pl[16] = 1, pl[17] = 191;
    mav::Timesync t;
    t.tc1 = INT64_MIN + 1, t.ts1 = 1000000000, t.target_system = 1, t.target_component = 191;
    std::uint8_t packed[18];
    mav::pack_message(t, packed);
    EXPECT_EQ(0, std::memcmp(packed, pl, sizeof pl));
    const auto frames = parse(wire, mav::encode_frame(h, 111, pl, sizeof pl, wire, sizeof wire));
    ASSERT_EQ(frames.size(), 1u);
    mav::Timesync back;
    ASSERT_TRUE(mav::decode_message(frames[0], back));
    EXPECT_EQ(back.tc1, t.tc1);
    EXPECT_EQ(back.ts1, t.ts1);
    EXPECT_EQ(back.target_component, 191u);
  }
  {
    std::uint8_t pl[54] = {};
    pl[0] = 4;  // MAV_SEVERITY_WARNING
    std::memcpy(pl + 1, "EKF3 IMU0 is using GPS", 22);
    pl[51] = 0x34, pl[52] = 0x12, pl[53] = 2;  // id 0x1234, chunk 2
    const auto frames = parse(wire, mav::encode_frame(h, 253, pl, sizeof pl, wire, sizeof wire));
    ASSERT_EQ(frames.size(), 1u);
    mav::Statustext st;
    ASSERT_TRUE(mav::decode_message(frames[0], st));
    EXPECT_EQ(st.severity, 4u);
    EXPECT_STREQ(st.text, "EKF3 IMU0 is using GPS");
    EXPECT_EQ(st.id, 0x1234u);
    EXPECT_EQ(st.chunk_seq, 2u);
  }
}

}  // namespace
