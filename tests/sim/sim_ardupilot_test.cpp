// The simulated ArduCopter (host_sim/sim SimArduPilot) on its own and against the firmware's real
// OffboardLink: ArduCopter's rules (nothing streamed until asked, NAV_TAKEOFF only in GUIDED,
// armed and landed, GUIDED targets move nothing while landed, a target during the climb ends
// it, auto-disarm on the ground) and the link's take-off (NAV_TAKEOFF once armed, no setpoint
// during the climb, Active at the altitude). A multicopter model flies what the autopilot asks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"
#include "cella/sim/sim_ardupilot.hpp"
#include "cella/sim/sim_px4.hpp"
#include "cella/sim/vehicles.hpp"

using namespace cella;
namespace mav = drivers::mavlink;

namespace {

// The firmware's link, the autopilot (ArduCopter or PX4) and a multicopter resting on the
// ground at the origin.
struct GroundRig {
  port::sim::VirtualClock clock;
  port::sim::SimSerialLink<8192> link{clock, 5};
  drivers::OffboardLink fw;
  std::unique_ptr<sim::SimAutopilot> ap;
  sim::UavModel uav{sim::UavConfig{}, sim::Vec3d::Zero(), 0.0};
  std::vector<drivers::LinkState> states;
  double max_z = 0.0;
  int setpoints_in_takeoff = 0;  ///< setpoints the autopilot received while the link was TakingOff

  GroundRig(const drivers::OffboardConfig& c, bool px4) : fw(link.a(), clock, c) {
    if (px4) {
      auto a = std::make_unique<sim::SimPx4>(link.b());
      a->start_landed();
      ap = std::move(a);
    } else {
      auto a = std::make_unique<sim::SimArduPilot>(link.b(), sim::SimArduPilot::Frame::Copter);
      a->start_landed();
      ap = std::move(a);
    }
  }
  // `climb_sp` > 0: the caller streams a position setpoint this high once Active (the
  // navigator's TakeOff climb); else nothing (the link holds).
  void run_for(double seconds, double climb_sp = 0.0) {
    const auto end = clock.now_us() + static_cast<port::Micros>(seconds * 1e6);
    while (clock.now_us() < end) {
      clock.advance_us(5000);
      if (fw.state() == drivers::LinkState::Active && climb_sp > 0.0) {
        drivers::SetpointEnu sp;
        sp.value = Vec3(0.0f, 0.0f, static_cast<float>(climb_sp));
        (void)fw.set_setpoint(sp);
      }
      fw.poll();
      if (states.empty() || states.back() != fw.state()) states.push_back(fw.state());
      const auto before = ap->setpoints_received();
      ap->poll(clock.now_us(), uav.position(), uav.velocity(), uav.yaw());
      if (fw.state() == drivers::LinkState::TakingOff)
        setpoints_in_takeoff += ap->setpoints_received() - before;
      if (ap->motors_driving()) {
        uav.step(ap->setpoint(), uav.position(), 0.005);
        uav.ground_contact(0.0);
      }
      max_z = std::max(max_z, uav.position().z());
    }
  }
  bool went_through(drivers::LinkState s) const {
    return std::find(states.begin(), states.end(), s) != states.end();
  }
};

// A bare MAVLink peer on the other end: sends commands and reads what the autopilot answers.
struct Peer {
  port::sim::VirtualClock clock;
  port::sim::SimSerialLink<8192> link{clock, 9};
  sim::SimArduPilot ap{link.b(), sim::SimArduPilot::Frame::Copter};
  mav::Parser parser;
  std::uint8_t seq = 0;
  std::vector<mav::CommandAck> acks;
  int positions = 0;
  sim::Vec3d pos = sim::Vec3d::Zero();

  template <class M>
  void send(const M& m) {
    mav::FrameHeader h;
    h.sysid = 1, h.compid = 191, h.seq = seq++;
    std::uint8_t buf[mav::kMaxFrameLen];
    const std::size_t n = mav::encode_message(h, m, buf, sizeof buf);
    link.a().write(buf, n);
  }
  std::uint8_t command(std::uint16_t id, float p1 = 0, float p2 = 0, float p7 = 0) {
    mav::CommandLong c;
    c.target_system = 1, c.target_component = 1;
    c.command = id;
    c.param[0] = p1, c.param[1] = p2, c.param[6] = p7;
    send(c);
    acks.clear();
    step(0.05);
    return acks.empty() ? 0xFF : acks.back().result;
  }
  void step(double seconds) {
    const auto end = clock.now_us() + static_cast<port::Micros>(seconds * 1e6);
    while (clock.now_us() < end) {
      clock.advance_us(10000);
      ap.poll(clock.now_us(), pos, sim::Vec3d::Zero(), 0.0);
      std::uint8_t in[1024];
      const auto io = link.a().read(in, sizeof in);
      parser.push(in, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
        if (r != mav::ParseResult::Frame) return;
        mav::CommandAck a;
        mav::LocalPositionNed lp;
        if (mav::decode_message(f, a)) acks.push_back(a);
        if (mav::decode_message(f, lp)) ++positions;
      });
    }
  }
};

constexpr std::uint8_t kAccepted = 0, kFailed = 4;

}  // namespace

TEST(SimArduCopter, StreamsNothingUntilAskedAndTakesOffOnlyInGuidedArmedAndLanded) {
  Peer p;
  p.ap.start_landed();
  p.step(2.0);
  EXPECT_EQ(p.positions, 0) << "ArduPilot streams LOCAL_POSITION_NED only when asked";
  EXPECT_EQ(p.command(mav::kCmdSetMessageInterval, static_cast<float>(mav::LocalPositionNed::kId), 50000),
            kAccepted);
  EXPECT_EQ(p.command(mav::kCmdSetMessageInterval, 12345.0f, 50000), kFailed) << "a message it cannot stream";
  p.step(1.0);
  EXPECT_GT(p.positions, 15);
  // STABILIZE, disarmed: no take-off; GUIDED disarmed: none either.
  EXPECT_EQ(p.command(mav::kCmdNavTakeoff, 0, 0, 2.5f), kFailed);
  EXPECT_EQ(p.command(mav::kCmdDoSetMode, 1, 4), kAccepted);
  EXPECT_EQ(p.ap.mode(), sim::SimArduPilot::kCopterGuided);
  EXPECT_EQ(p.command(mav::kCmdNavTakeoff, 0, 0, 2.5f), kFailed) << "not armed";
  EXPECT_EQ(p.command(mav::kCmdComponentArmDisarm, 1), kAccepted);
  EXPECT_EQ(p.command(mav::kCmdNavTakeoff, 0, 0, -1.0f), kFailed) << "below where it is";
  // A GUIDED target while landed moves nothing.
  mav::SetPositionTargetLocalNed sp;
  sp.target_system = 1;
  sp.z = -3.0f;
  sp.type_mask = 0x0DF8;  // position only
  p.send(sp);
  p.step(0.1);
  EXPECT_EQ(p.ap.counters().setpoints_ignored_landed, 1u);
  EXPECT_FALSE(p.ap.motors_driving());
  EXPECT_EQ(p.command(mav::kCmdNavTakeoff, 0, 0, 2.5f), kAccepted);
  EXPECT_TRUE(p.ap.motors_driving());
  EXPECT_EQ(p.command(mav::kCmdNavTakeoff, 0, 0, 2.5f), kFailed) << "can't take off again";
  EXPECT_EQ(p.command(mav::kCmdComponentArmDisarm, 0), kFailed) << "no disarm in the air";
}

TEST(SimArduCopter, DisarmsItselfOnTheGroundAfterDisarmDelay) {
  Peer p;
  p.ap.start_landed();
  ASSERT_EQ(p.command(mav::kCmdDoSetMode, 1, 4), kAccepted);
  ASSERT_EQ(p.command(mav::kCmdComponentArmDisarm, 1), kAccepted);
  p.step(9.5);
  EXPECT_TRUE(p.ap.armed());
  p.step(1.0);
  EXPECT_FALSE(p.ap.armed()) << "DISARM_DELAY 10 s";
  EXPECT_EQ(p.ap.counters().auto_disarms, 1u);
}

// The link: GUIDED, armed, NAV_TAKEOFF to takeoff_altitude, nothing streamed while it climbs,
// Active at the altitude; the copter's climb is not cut short.
TEST(SimArduCopter, OffboardLinkTakesOffWithNavTakeoffAndStreamsOnlyAtTheTop) {
  drivers::OffboardConfig c;
  c.profile = drivers::AutopilotProfile::ArduCopter;
  c.takeoff_altitude = 2.5f;
  GroundRig r(c, false);
  r.fw.engage();
  EXPECT_TRUE(r.fw.climb_pending());
  r.run_for(3.0);
  EXPECT_LT(r.max_z, 0.01) << "before NAV_TAKEOFF it stays on the ground";
  r.run_for(12.0);
  EXPECT_TRUE(r.went_through(drivers::LinkState::TakingOff));
  EXPECT_EQ(r.fw.state(), drivers::LinkState::Active) << drivers::to_string(r.fw.state());
  EXPECT_FALSE(r.fw.climb_pending());
  EXPECT_EQ(r.fw.counters().takeoff_attempts, 1u);
  EXPECT_EQ(r.setpoints_in_takeoff, 0);
  const auto& ap = static_cast<const sim::SimArduPilot&>(*r.ap);
  EXPECT_EQ(ap.counters().takeoffs, 1u);
  EXPECT_EQ(ap.counters().takeoff_aborts, 0u);
  EXPECT_GT(ap.counters().setpoints_ignored_landed, 0u) << "the pre-stream reached it on the ground";
  EXPECT_NEAR(r.uav.position().z(), 2.5, 0.25);
  EXPECT_TRUE(r.ap->armed());
}

// Without take-off configured the link arms and goes Active on the ground, and ArduCopter
// (no NAV_TAKEOFF) stays there and disarms itself: the case the take-off exists for.
TEST(SimArduCopter, WithoutNavTakeoffItStaysOnTheGroundAndDisarms) {
  drivers::OffboardConfig c;
  c.profile = drivers::AutopilotProfile::ArduCopter;
  GroundRig r(c, false);
  r.fw.engage();
  r.run_for(4.0, 2.5);
  EXPECT_FALSE(r.went_through(drivers::LinkState::TakingOff));
  EXPECT_TRUE(r.went_through(drivers::LinkState::Active));
  r.run_for(12.0, 2.5);
  EXPECT_LT(r.max_z, 0.01);
  EXPECT_FALSE(r.ap->armed()) << "DISARM_DELAY";
}

// PX4 from the ground: no command, OFFBOARD and a climb setpoint; landed until the setpoint
// asks for a climb, disarmed by COM_DISARM_PRFLT when none comes.
TEST(SimPx4Ground, TakesOffInOffboardOnlyForAClimbSetpoint) {
  drivers::OffboardConfig c;
  {
    GroundRig r(c, true);
    r.fw.engage();
    r.run_for(14.0, 2.5);
    EXPECT_EQ(r.fw.state(), drivers::LinkState::Active);
    EXPECT_EQ(r.fw.counters().takeoff_attempts, 0u);
    EXPECT_NEAR(r.uav.position().z(), 2.5, 0.2);
  }
  {
    GroundRig r(c, true);
    r.fw.engage();
    r.run_for(16.0);  // the link's hold: a setpoint where it stands
    EXPECT_LT(r.max_z, 0.01);
    EXPECT_FALSE(r.ap->armed()) << "COM_DISARM_PRFLT";
  }
}
