// The offboard link against a simulated PX4: the autopilot accepts OFFBOARD only after it
// has seen a second of setpoint stream, denies the first arm, and later goes silent. The
// link's states, retries, rates, frame conversion and loss detection must follow.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "sim_px4.hpp"
#include "test_doubles.hpp"

namespace {

using namespace cella::drivers;
namespace mav = cella::drivers::mavlink;
using cella::Vec3;
using cella::port::Micros;
using cella::test::SimPx4;

struct Rig {
  cella::test::ByteChannel<> up, down;  // up: link -> autopilot
  cella::test::SerialEnd link_end{down, up}, ap_end{up, down};
  cella::test::ManualClock clock;
  std::unique_ptr<OffboardLink> link;
  std::unique_ptr<SimPx4> ap;
  std::vector<std::pair<Micros, LinkState>> transitions;

  explicit Rig(OffboardConfig cfg) {
    link = std::make_unique<OffboardLink>(link_end, clock, cfg);
    ap = std::make_unique<SimPx4>(ap_end, cfg.profile);
    transitions.emplace_back(0, link->state());
  }
  // Runs both sides in 10 ms steps; the link's calls are allocation-guarded.
  void run_until(Micros end) {
    transitions.reserve(transitions.size() + 64);
    while (clock.now < end) {
      clock.now += 10000;
      ap->step(clock.now);
      {
        cella::test::AllocationGuard guard("OffboardLink::poll");
        link->poll();
      }
      if (link->state() != transitions.back().second) transitions.emplace_back(clock.now, link->state());
    }
  }
  Micros entered(LinkState s) const {
    for (auto& t : transitions)
      if (t.second == s) return t.first;
    return 0;
  }
};

TEST(OffboardLink, Px4HandshakeFollowsTheAutopilot) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.link->engage();
  rig.run_until(8000000);
  const auto& c = rig.link->counters();

  // WaitingForAutopilot -> PreStreaming -> RequestingMode -> Arming -> Active, in order.
  std::vector<LinkState> seq;
  for (auto& t : rig.transitions) seq.push_back(t.second);
  const std::vector<LinkState> want = {LinkState::WaitingForAutopilot, LinkState::PreStreaming,
                                       LinkState::RequestingMode, LinkState::Arming, LinkState::Active};
  ASSERT_EQ(seq, want);
  // The mode was asked for only after prestream_us of setpoints.
  ASSERT_FALSE(rig.ap->commands.empty());
  const Micros first_sp = rig.ap->setpoint_times.front();
  EXPECT_GE(rig.entered(LinkState::RequestingMode) - first_sp, cfg.prestream_us - 20000);
  EXPECT_EQ(rig.ap->commands[0].command, mav::kCmdDoSetMode);
  EXPECT_EQ(rig.ap->commands[0].param[1], 6.0f);  // PX4 OFFBOARD
  EXPECT_EQ(rig.ap->mode_denials, 0);
  EXPECT_EQ(c.mode_attempts, 1u);
  // The first arm is denied and retried once.
  EXPECT_EQ(rig.ap->arm_requests, 2);
  EXPECT_EQ(c.arm_attempts, 2u);
  EXPECT_EQ(c.acks_rejected, 1u);
  EXPECT_EQ(c.acks_accepted, 2u);
  EXPECT_EQ(rig.ap->commands[2].confirmation, 1u);  // a retransmission says so
  EXPECT_TRUE(rig.ap->armed);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_EQ(rig.link->parser_counters().crc_errors, 0u);
}

TEST(OffboardLink, ModeConfirmedByHeartbeatNotByAck) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.link->engage();
  // Run until the ACK for the mode has certainly arrived but before the next heartbeat.
  rig.run_until(1000000);
  ASSERT_EQ(rig.link->state(), LinkState::PreStreaming);
  while (rig.link->counters().acks_accepted == 0 && rig.clock.now < 4000000)
    rig.run_until(rig.clock.now + 10000);
  ASSERT_EQ(rig.link->counters().acks_accepted, 1u);
  EXPECT_EQ(rig.link->state(), LinkState::RequestingMode);  // accepted, but no heartbeat shows it yet
  const Micros acked = rig.clock.now;
  rig.run_until(acked + 1100000);  // the next autopilot heartbeat shows OFFBOARD
  EXPECT_NE(rig.link->state(), LinkState::RequestingMode);
}

TEST(OffboardLink, TooShortAStreamIsDeniedThenRetriedUntilAccepted) {
  OffboardConfig cfg;
  cfg.prestream_us = 400000;  // shorter than the autopilot's one second
  cfg.retry_delay_us = 300000;
  Rig rig(cfg);
  rig.link->engage();
  rig.run_until(8000000);
  const auto& c = rig.link->counters();
  EXPECT_GE(rig.ap->mode_denials, 1);
  EXPECT_EQ(c.mode_attempts, static_cast<std::uint32_t>(rig.ap->mode_denials) + 1u);
  EXPECT_EQ(c.acks_rejected, static_cast<std::uint32_t>(rig.ap->mode_denials) + 1u);  // + the arm denial
  EXPECT_EQ(rig.link->state(), LinkState::Active);
}

TEST(OffboardLink, RetriesAreLimited) {
  OffboardConfig cfg;
  cfg.prestream_us = 100000;
  cfg.retry_delay_us = 50000;
  cfg.max_attempts = 3;
  Rig rig(cfg);
  rig.link->engage();
  rig.run_until(600000);  // the autopilot denies everything before one second of stream
  EXPECT_EQ(rig.link->state(), LinkState::Failed);
  EXPECT_EQ(rig.link->counters().mode_attempts, 3u);
  EXPECT_EQ(rig.ap->mode_denials, 3);
  // Failed stops the stream. engage() starts over from PreStreaming with a fresh budget; the
  // stream is again too short for this autopilot, so it fails the same way.
  rig.link->engage();
  EXPECT_EQ(rig.link->state(), LinkState::PreStreaming);
  rig.run_until(rig.clock.now + 600000);
  EXPECT_EQ(rig.link->state(), LinkState::Failed);
  EXPECT_EQ(rig.link->counters().mode_attempts, 6u);
}

TEST(OffboardLink, MissingAcksAreRetriedOnTimeoutThenFail) {
  OffboardConfig cfg;
  cfg.ack_timeout_us = 400000;
  cfg.max_attempts = 4;
  Rig rig(cfg);
  rig.ap->ignore_commands = true;
  rig.link->engage();
  rig.run_until(6000000);
  EXPECT_EQ(rig.link->state(), LinkState::Failed);
  EXPECT_EQ(rig.link->counters().mode_attempts, 4u);
  EXPECT_EQ(rig.link->counters().ack_timeouts, 4u);  // every attempt timed out; the 4th ends in Failed
  ASSERT_EQ(rig.ap->commands.size(), 4u);
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_EQ(rig.ap->commands[i].confirmation, i);
    EXPECT_NEAR(static_cast<double>(rig.ap->commands[i].param[1]), 6.0, 0.0);
  }
}

TEST(OffboardLink, LinkLossIsDetectedAfterTheTimeout) {
  OffboardConfig cfg;
  cfg.link_timeout_us = 3000000;
  Rig rig(cfg);
  rig.link->engage();
  rig.run_until(6000000);
  ASSERT_EQ(rig.link->state(), LinkState::Active);
  rig.ap->silent_after = rig.clock.now;
  // The last heartbeat came at most 1 s before the drop.
  rig.run_until(rig.clock.now + 5000000);
  EXPECT_EQ(rig.link->state(), LinkState::LinkLost);
  EXPECT_EQ(rig.link->counters().link_losses, 1u);
  const Micros lost = rig.entered(LinkState::LinkLost);
  const Micros last_hb = rig.ap->silent_after - 1000000;
  EXPECT_GT(lost, rig.ap->silent_after);
  EXPECT_GE(lost - last_hb, cfg.link_timeout_us);
  EXPECT_LE(lost - rig.ap->silent_after, cfg.link_timeout_us + 20000);
  // The link keeps sending heartbeats but no setpoints once lost.
  const std::size_t sps = rig.ap->setpoint_times.size();
  const int hbs = rig.ap->gcs_heartbeats;
  rig.run_until(rig.clock.now + 2000000);
  EXPECT_EQ(rig.ap->setpoint_times.size(), sps);
  EXPECT_GE(rig.ap->gcs_heartbeats, hbs + 1);
  // When the autopilot comes back the link is up again but does not re-engage by itself.
  rig.ap->silent_after = 0;
  rig.run_until(rig.clock.now + 1500000);
  EXPECT_EQ(rig.link->state(), LinkState::Standby);
}

TEST(OffboardLink, RatesAndFrameConversion) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.link->engage();
  SetpointEnu sp;
  sp.kind = SetpointEnu::Kind::PositionYaw;
  sp.value = Vec3(1.0f, 2.0f, 3.0f);  // 1 m east, 2 m north, 3 m up
  sp.yaw = 0.0f;                      // facing east
  rig.run_until(3000000);
  for (int i = 0; i < 300; ++i) {
    ASSERT_EQ(rig.link->set_setpoint(sp), SetpointError::None);
    rig.run_until(rig.clock.now + 10000);
  }
  const auto& last = rig.ap->last_sp;
  EXPECT_FLOAT_EQ(last.x, 2.0f);             // north
  EXPECT_FLOAT_EQ(last.y, 1.0f);             // east
  EXPECT_FLOAT_EQ(last.z, -3.0f);            // down
  EXPECT_NEAR(last.yaw, 1.5707963f, 1e-6f);  // east is +90 deg in NED
  EXPECT_EQ(last.type_mask, 0x09F8);         // position + yaw
  EXPECT_EQ(last.coordinate_frame, mav::kFrameLocalNed);
  // At least 20 setpoints in every second of stream, about one heartbeat per second.
  const auto& t = rig.ap->setpoint_times;
  for (Micros from = t.front(); from + 1000000 <= t.back(); from += 500000) {
    int n = 0;
    for (Micros x : t) n += (x >= from && x < from + 1000000) ? 1 : 0;
    EXPECT_GE(n, 20) << "window at " << from;
  }
  const auto& h = rig.ap->heartbeat_times;
  ASSERT_GE(h.size(), 5u);
  for (std::size_t i = 1; i < h.size(); ++i) EXPECT_NEAR(static_cast<double>(h[i] - h[i - 1]), 1e6, 20000.0);
  // Pose in ENU: the sim reports NED (2 N, 1 E, 3 up).
  const VehiclePose& p = rig.link->pose();
  ASSERT_TRUE(p.valid);
  EXPECT_FLOAT_EQ(p.position.x(), 1.0f);
  EXPECT_FLOAT_EQ(p.position.y(), 2.0f);
  EXPECT_FLOAT_EQ(p.position.z(), 3.0f);
  EXPECT_FLOAT_EQ(p.velocity.y(), 0.5f);
  EXPECT_FLOAT_EQ(p.velocity.z(), 0.25f);
}

TEST(OffboardLink, OdometryPoseArrivesInEnuFlu) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.ap->send_odometry = true;
  rig.run_until(500000);
  const VehiclePose& p = rig.link->pose();
  ASSERT_TRUE(p.valid);
  ASSERT_TRUE(p.has_attitude);
  EXPECT_FLOAT_EQ(p.position.x(), 1.0f);
  EXPECT_FLOAT_EQ(p.position.y(), 2.0f);
  EXPECT_FLOAT_EQ(p.position.z(), 3.0f);
  // 1 m/s forward while facing east: east in ENU.
  EXPECT_NEAR(p.velocity.x(), 1.0f, 1e-6f);
  EXPECT_NEAR(p.velocity.y(), 0.0f, 1e-6f);
  EXPECT_NEAR(p.velocity.z(), 0.0f, 1e-6f);
  // Facing east with FLU body axes is the identity attitude in ENU.
  EXPECT_NEAR(p.attitude.w, 1.0f, 1e-6f);
  EXPECT_NEAR(p.attitude.x, 0.0f, 1e-6f);
  EXPECT_NEAR(p.attitude.y, 0.0f, 1e-6f);
  EXPECT_NEAR(p.attitude.z, 0.0f, 1e-6f);
}

TEST(NedEnu, YawAndAttitudeConventions) {
  const float pi = 3.14159265f;
  EXPECT_NEAR(yaw_enu_to_ned(0.0f), pi / 2, 1e-6f);  // east
  EXPECT_NEAR(yaw_enu_to_ned(pi / 2), 0.0f, 1e-6f);  // north
  EXPECT_NEAR(yaw_enu_to_ned(-pi / 2), -pi, 1e-6f);  // south: +-pi, wrapped to [-pi, pi)
  EXPECT_NEAR(yaw_enu_to_ned(pi), -pi / 2, 1e-6f);   // west
  EXPECT_NEAR(yaw_ned_to_enu(yaw_enu_to_ned(0.3f)), 0.3f, 1e-6f);
  EXPECT_EQ(ned_to_enu(Vec3(1, 2, 3)), Vec3(2, 1, -3));
  EXPECT_EQ(enu_to_ned(ned_to_enu(Vec3(1, 2, 3))), Vec3(1, 2, 3));
  // Level, nose north (identity in NED/FRD) is yaw +90 deg about up in ENU/FLU.
  const Quat q = quat_ned_frd_to_enu_flu(Quat{});
  EXPECT_NEAR(q.w, 0.70710678f, 1e-6f);
  EXPECT_NEAR(q.z, 0.70710678f, 1e-6f);
  // Rotating the FLU body x axis by it gives north.
  const Vec3 nose = rotate(q, Vec3(1, 0, 0));
  EXPECT_NEAR(nose.x(), 0.0f, 1e-6f);
  EXPECT_NEAR(nose.y(), 1.0f, 1e-6f);
  // Body FRD y (right wing) of a north-facing vehicle points east; in FLU, left wing points west.
  const Vec3 left = rotate(q, Vec3(0, 1, 0));
  EXPECT_NEAR(left.x(), -1.0f, 1e-6f);
}

// Offers `good` then `bad` every 10 ms for `periods` periods: good is taken, bad refused
// (both without allocating), so good is what the link keeps streaming.
void stream_refusing(Rig& rig, const SetpointEnu& good, const SetpointEnu& bad, int periods) {
  for (int i = 0; i < periods; ++i) {
    {
      cella::test::AllocationGuard guard("set_setpoint");
      ASSERT_EQ(rig.link->set_setpoint(good), SetpointError::None);
      EXPECT_EQ(rig.link->set_setpoint(bad), SetpointError::NotFinite);
    }
    rig.run_until(rig.clock.now + 10000);
  }
}

TEST(OffboardLink, PositionWithVelocityFeedForwardInNed) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.link->engage();
  SetpointEnu sp;
  sp.kind = SetpointEnu::Kind::PositionYaw;
  sp.value = Vec3(1.0f, 2.0f, 3.0f);
  sp.yaw = 0.0f;
  sp.has_velocity_ff = true;
  sp.velocity_ff = Vec3(0.5f, -0.25f, 0.125f);  // east, south, up
  SetpointEnu bad = sp;
  bad.velocity_ff.x() = std::numeric_limits<float>::infinity();
  rig.run_until(3000000);
  stream_refusing(rig, sp, bad, 100);
  const auto& last = rig.ap->last_sp;
  EXPECT_FLOAT_EQ(last.x, 2.0f);
  EXPECT_FLOAT_EQ(last.y, 1.0f);
  EXPECT_FLOAT_EQ(last.z, -3.0f);
  EXPECT_FLOAT_EQ(last.vx, -0.25f);   // north
  EXPECT_FLOAT_EQ(last.vy, 0.5f);     // east
  EXPECT_FLOAT_EQ(last.vz, -0.125f);  // down
  // MAVLink POSITION_TARGET_TYPEMASK: position (bits 0-2) and velocity (3-5) used, accel
  // (6-8) and yaw rate (11) ignored, yaw (10) used.
  EXPECT_EQ(last.type_mask, 0x09C0);
}

TEST(OffboardLink, NonFiniteSetpointsAreRefusedAndTheOldOneKept) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.link->engage();
  SetpointEnu good;
  good.kind = SetpointEnu::Kind::VelocityYawRate;
  good.value = Vec3(0.5f, 0.0f, 0.0f);
  good.yaw_rate = 0.25f;
  SetpointEnu bad = good;
  bad.value.y() = std::numeric_limits<float>::quiet_NaN();
  rig.run_until(2000000);
  stream_refusing(rig, good, bad, 50);
  EXPECT_EQ(rig.link->counters().setpoints_rejected, 50u);
  const auto& last = rig.ap->last_sp;
  EXPECT_FLOAT_EQ(last.vx, 0.0f);  // north
  EXPECT_FLOAT_EQ(last.vy, 0.5f);  // east
  EXPECT_FLOAT_EQ(last.yaw_rate, -0.25f);
  EXPECT_EQ(last.type_mask, 0x05C7);  // velocity + yaw rate
}

TEST(OffboardLink, OtherMessagesGoOutOnTheSameLink) {
  OffboardConfig cfg;
  Rig rig(cfg);
  mav::ObstacleDistance od;
  od.min_distance = 20, od.max_distance = 1200, od.increment_f = 5.0f, od.frame = 12;
  for (auto& d : od.distances) d = 65535;
  {
    cella::test::AllocationGuard guard("send_message");
    EXPECT_TRUE(rig.link->send_message(od));
  }
  rig.run_until(100000);
  ASSERT_EQ(rig.ap->other.size(), 1u);
  EXPECT_EQ(rig.ap->other[0], mav::ObstacleDistance::kId);
}

TEST(OffboardLink, PartialSerialWritesLoseNothing) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.link_end.max_write = 7;  // a slow UART that takes 7 bytes per call
  rig.link->engage();
  rig.run_until(5000000);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_GT(rig.link_end.counters().partial_writes, 0u);
  EXPECT_EQ(rig.link->counters().tx_overflow, 0u);
}

TEST(OffboardLink, ArduCopterGuidedProfile) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduCopter;
  Rig rig(cfg);
  rig.link->engage();
  rig.run_until(6000000);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  ASSERT_FALSE(rig.ap->commands.empty());
  EXPECT_EQ(rig.ap->commands[0].param[1], 4.0f);  // GUIDED
  EXPECT_EQ(rig.ap->custom_mode, 4u);
}

TEST(OffboardLink, ArduRoverWithoutAHeadingIsSentAStop) {
  OffboardConfig cfg;
  cfg.profile = AutopilotProfile::ArduRover;
  Rig rig(cfg);  // this autopilot never sends ATTITUDE or ODOMETRY: the heading stays unknown
  rig.link->engage();
  SetpointEnu sp;
  sp.kind = SetpointEnu::Kind::VelocityYawRate;
  sp.value = Vec3(1.0f, 0.0f, 0.0f);
  rig.run_until(1000000);
  for (int i = 0; i < 400; ++i) {
    rig.link->set_setpoint(sp);
    rig.run_until(rig.clock.now + 10000);
  }
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_EQ(rig.ap->commands[0].param[1], 15.0f);
  // Velocity (bits 3, 4) and yaw rate (bit 11) used, position, vz, acceleration and yaw
  // ignored, all zero: Rover's "turn rate and speed" with 0 and 0.
  EXPECT_EQ(rig.ap->last_sp.type_mask, 0x05E7);
  EXPECT_EQ(rig.ap->last_sp.vx, 0.0f);
  EXPECT_EQ(rig.ap->last_sp.vy, 0.0f);
  EXPECT_EQ(rig.ap->last_sp.yaw_rate, 0.0f);
}

// PX4's rover_ackermann AckermannOffboardMode::offboardControl: a position setpoint is a
// target; a velocity becomes speed |v| (forward) and yaw atan2(vy, vx).
TEST(OffboardLink, Px4RoverDrivesForwardAndHoldsForStopAndReverse) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.ap->vehicle_type = 10;     // MAV_TYPE_GROUND_ROVER
  rig.ap->send_odometry = true;  // facing east at N 2, E 1
  rig.link->engage();
  rig.run_until(5000000);
  ASSERT_EQ(rig.link->state(), LinkState::Active);
  auto drive = [&](Vec3 v) {
    SetpointEnu sp;
    sp.kind = SetpointEnu::Kind::VelocityYawRate;
    sp.value = v;
    sp.use_yaw = false;
    for (int i = 0; i < 20; ++i) {
      rig.link->set_setpoint(sp);
      rig.run_until(rig.clock.now + 10000);
    }
    return rig.ap->last_sp;
  };
  const auto forward = drive(Vec3(1.0f, 0.0f, 0.0f));  // east, the way the car faces
  ASSERT_EQ(forward.type_mask & 0x0007, 0x0007);       // position ignored: a velocity
  EXPECT_NEAR(std::hypot(forward.vx, forward.vy), 1.0f, 1e-6f);
  EXPECT_NEAR(std::atan2(forward.vy, forward.vx), 1.5707963f, 1e-6f);  // yaw east: no turn
  for (const Vec3& v : {Vec3(-0.5f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, 0.0f)}) {
    const auto held = drive(v);             // reverse, then stop
    ASSERT_EQ(held.type_mask & 0x0007, 0);  // position used: PX4 holds it
    EXPECT_FLOAT_EQ(held.x, 2.0f);
    EXPECT_FLOAT_EQ(held.y, 1.0f);
  }
  EXPECT_GE(rig.link->counters().rover_reverse_held, 3u);  // 200 ms of reverse at 20 Hz
}

TEST(OffboardLink, Px4IsAskedOnlyForWhatItDoesNotStream) {
  OffboardConfig cfg;
  Rig rig(cfg);  // streams LOCAL_POSITION_NED but no ATTITUDE
  rig.run_until(cfg.stream_wait_us - 100000);
  EXPECT_TRUE(rig.ap->stream_requests.empty());  // PX4 gets time to stream on its own
  rig.run_until(cfg.stream_wait_us + 500000);
  ASSERT_EQ(rig.ap->stream_requests.size(), 1u);
  EXPECT_EQ(rig.ap->stream_requests[0].param[0], 30.0f);  // ATTITUDE
  EXPECT_EQ(rig.ap->stream_requests[0].param[1], 50000.0f);
  EXPECT_EQ(rig.link->counters().stream_requests_accepted, 1u);
}

TEST(OffboardLink, Px4StreamingOdometryIsAskedForNothing) {
  OffboardConfig cfg;
  Rig rig(cfg);
  rig.ap->send_odometry = true;  // ODOMETRY carries position and attitude
  rig.run_until(cfg.stream_wait_us + 2000000);
  EXPECT_TRUE(rig.ap->stream_requests.empty());
  EXPECT_TRUE(rig.link->pose().has_yaw);
}

}  // namespace
