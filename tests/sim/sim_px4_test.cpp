// The simulated PX4 against the firmware's real OffboardLink over a simulated serial link:
// the handshake reaches Active (mode and arming confirmed by HEARTBEAT), setpoints arrive in
// ENU (with velocity and acceleration feed-forward), and PX4's own rules hold (no OFFBOARD
// without a stream, failsafe on stream loss: brake, then hold).
#include <gtest/gtest.h>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"
#include "cella/sim/sim_px4.hpp"

using namespace cella;

namespace {
struct Rig {
  port::sim::VirtualClock clock;
  port::sim::SimSerialLink<8192> link{clock, 3};
  drivers::OffboardLink fw{link.a(), clock, drivers::OffboardConfig{}};
  sim::SimPx4 px4{link.b()};
  sim::Vec3d pos{1, 2, 3};
  sim::Vec3d vel{0.1, 0, 0};
  bool feed_forward = false;  // stream velocity and acceleration feed-forward too
  void run_for(double seconds, bool stream) {
    const auto end = clock.now_us() + static_cast<port::Micros>(seconds * 1e6);
    while (clock.now_us() < end) {
      clock.advance_us(5000);
      if (stream) {
        drivers::SetpointEnu sp;
        sp.value = Vec3(4.0f, -5.0f, 6.0f);
        sp.yaw = 0.5f;
        sp.has_velocity_ff = sp.has_accel_ff = feed_forward;
        sp.velocity_ff = Vec3(0.5f, 0.25f, -0.125f);
        sp.accel_ff = Vec3(0.75f, -0.5f, 0.25f);
        (void)fw.set_setpoint(sp);
      }
      fw.poll();
      px4.poll(clock.now_us(), pos, vel, 0.0);
    }
  }
};
}  // namespace

TEST(SimPx4, OffboardLinkHandshakeReachesActiveAndSetpointsArriveInEnu) {
  Rig r;
  r.fw.engage();
  r.run_for(8.0, true);
  EXPECT_EQ(r.fw.state(), drivers::LinkState::Active) << drivers::to_string(r.fw.state());
  EXPECT_TRUE(r.px4.offboard());
  EXPECT_TRUE(r.px4.armed());
  const auto sp = r.px4.setpoint();
  EXPECT_NEAR(sp.position.x(), 4.0, 1e-5);
  EXPECT_NEAR(sp.position.y(), -5.0, 1e-5);
  EXPECT_NEAR(sp.position.z(), 6.0, 1e-5);
  EXPECT_NEAR(sp.yaw, 0.5, 1e-5);
  // The firmware sees the pose the PX4 reports, back in ENU.
  EXPECT_TRUE(r.fw.pose().valid);
  EXPECT_NEAR(r.fw.pose().position.x(), 1.0f, 1e-5f);
  EXPECT_NEAR(r.fw.pose().position.y(), 2.0f, 1e-5f);
  EXPECT_NEAR(r.fw.pose().position.z(), 3.0f, 1e-5f);
  EXPECT_GT(r.px4.counters().setpoints, 100u);
  EXPECT_GE(r.px4.counters().acks_accepted, 2u);  // mode + arm
}

TEST(SimPx4, VelocityAndAccelerationFeedForwardArriveInEnu) {
  Rig r;
  r.feed_forward = true;
  r.fw.engage();
  r.run_for(8.0, true);
  ASSERT_TRUE(r.px4.offboard());
  const auto sp = r.px4.setpoint();
  EXPECT_NEAR((sp.velocity - sim::Vec3d(0.5, 0.25, -0.125)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((sp.acceleration - sim::Vec3d(0.75, -0.5, 0.25)).norm(), 0.0, 1e-6);
  // Without the feed-forward the same link sends neither (type_mask bits set).
  r.feed_forward = false;
  r.run_for(0.5, true);
  EXPECT_EQ(r.px4.setpoint().velocity, sim::Vec3d::Zero());
  EXPECT_EQ(r.px4.setpoint().acceleration, sim::Vec3d::Zero());
}

// Stream loss: PX4 leaves OFFBOARD and, as its Position mode does, brakes from the vehicle's
// velocity at MPC_ACC_HOR (3 m/s^2) and holds where that stops: ahead of where the vehicle
// was, never back at it.
TEST(SimPx4, StreamLossLeavesOffboardBrakesAndHoldsWhereItStops) {
  Rig r;
  r.fw.engage();
  r.run_for(8.0, true);
  ASSERT_TRUE(r.px4.offboard());
  r.pos = sim::Vec3d(7, 7, 7);
  r.vel = sim::Vec3d(1.5, 0, 0);
  r.fw.disengage();
  r.run_for(1.2, false);  // offboard loss after COM_OF_LOSS_T = 1 s
  r.vel = sim::Vec3d::Zero();
  double last_x = 7.0;
  bool decelerating = true;
  for (int i = 0; i < 200; ++i) {
    r.run_for(0.005, false);
    const auto sp = r.px4.setpoint();
    EXPECT_GE(sp.position.x(), last_x - 1e-12) << i;  // forward only
    decelerating = decelerating && sp.acceleration.x() <= 0.0;
    last_x = sp.position.x();
  }
  EXPECT_TRUE(decelerating);
  EXPECT_FALSE(r.px4.offboard());
  EXPECT_EQ(r.px4.counters().offboard_losses, 1u);
  const auto held = r.px4.setpoint();
  EXPECT_EQ(held.velocity, sim::Vec3d::Zero());
  EXPECT_NEAR(held.position.x(), 7.0 + 1.5 * 1.5 / (2.0 * 3.0), 0.01);  // v^2 / (2 a)
  EXPECT_EQ(held.position.y(), 7.0);
  EXPECT_EQ(held.position.z(), 7.0);
  EXPECT_NE(r.fw.state(), drivers::LinkState::Active);
}

TEST(SimPx4, RefusesOffboardWithoutASetpointStream) {
  port::sim::VirtualClock clock;
  port::sim::SimSerialLink<4096> link{clock, 1};
  sim::SimPx4 px4{link.b()};
  namespace mav = drivers::mavlink;
  mav::CommandLong cmd;
  cmd.command = mav::kCmdDoSetMode;
  cmd.target_system = 1;
  cmd.param[0] = 1;
  cmd.param[1] = 6;  // OFFBOARD
  std::uint8_t buf[mav::kMaxFrameLen];
  const auto n = mav::encode_message(mav::FrameHeader{}, cmd, buf, sizeof buf);
  ASSERT_EQ(link.a().write(buf, n).bytes, n);
  px4.poll(1000, sim::Vec3d::Zero(), sim::Vec3d::Zero(), 0.0);
  EXPECT_FALSE(px4.offboard());
  // The reply carries TEMPORARILY_REJECTED.
  std::uint8_t in[2048];
  const auto io = link.a().read(in, sizeof in);
  mav::Parser p;
  bool saw = false;
  p.push(in, io.bytes, [&](const mav::Frame& f, mav::ParseResult) {
    mav::CommandAck a;
    if (mav::decode_message(f, a)) {
      saw = true;
      EXPECT_EQ(a.result, static_cast<std::uint8_t>(mav::MavResult::TemporarilyRejected));
    }
  });
  EXPECT_TRUE(saw);
  EXPECT_EQ(px4.counters().acks_rejected, 1u);
}
