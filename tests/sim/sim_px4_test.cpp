// The simulated PX4 against the firmware's real OffboardLink over a simulated serial link:
// the handshake reaches Active (mode and arming confirmed by HEARTBEAT), setpoints arrive in
// ENU, and PX4's own rules hold (no OFFBOARD without a stream, failsafe on stream loss).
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
  void run_for(double seconds, bool stream) {
    const auto end = clock.now_us() + static_cast<port::Micros>(seconds * 1e6);
    while (clock.now_us() < end) {
      clock.advance_us(5000);
      if (stream) {
        drivers::SetpointEnu sp;
        sp.value = Vec3(4.0f, -5.0f, 6.0f);
        sp.yaw = 0.5f;
        (void)fw.set_setpoint(sp);
      }
      fw.poll();
      px4.poll(clock.now_us(), pos, sim::Vec3d(0.1, 0, 0));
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

TEST(SimPx4, StreamLossLeavesOffboardAndHoldsWhereTheVehicleIs) {
  Rig r;
  r.fw.engage();
  r.run_for(8.0, true);
  ASSERT_TRUE(r.px4.offboard());
  r.pos = sim::Vec3d(7, 7, 7);
  r.fw.disengage();
  r.run_for(2.0, false);
  EXPECT_FALSE(r.px4.offboard());
  EXPECT_EQ(r.px4.counters().offboard_losses, 1u);
  EXPECT_EQ(r.px4.setpoint().position, sim::Vec3d(7, 7, 7));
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
  px4.poll(1000, sim::Vec3d::Zero(), sim::Vec3d::Zero());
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
