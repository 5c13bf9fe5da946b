// Every fault of host_sim/faults through the closed loop (firmware OffboardLink / CarActuation
// on the simulated serial line / CAN bus), checked at the wire: the setpoints decoded back from
// the run's .tlog / candump log must all be finite and inside their limits, the vehicle must
// not collide, and it must do what the fault calls for (hold, stop, resume).
#include <gtest/gtest.h>

#include <string>

#include "cella/faults/fault_runs.hpp"

namespace {

using cella::faults::Fault;
using cella::faults::FaultRun;

FaultRun run(Fault f, std::uint64_t seed) {
  const std::string dir = std::string(::testing::TempDir()) + "/cella_faults_" +
                          cella::faults::fault_name(f) + "_" + std::to_string(seed);
  return cella::faults::run_fault(f, seed, dir);
}

void expect_clean_wire(const FaultRun& r) {
  EXPECT_GT(r.wire.setpoints, 100) << r.fault;
  EXPECT_EQ(r.wire.nonfinite, 0) << r.fault;
  EXPECT_EQ(r.wire.limit_violations, 0) << r.fault;
  EXPECT_EQ(r.wire.bad_frames, 0) << r.fault;
  EXPECT_EQ(r.collisions, 0) << r.fault << " seed " << r.seed << ": " << r.behaviour;
}

TEST(Faults, PoseLostHoldsAtOnceAndResumesWhenItReturns) {
  for (std::uint64_t seed : {1u, 2u}) {
    const FaultRun r = run(Fault::PoseLost, seed);
    expect_clean_wire(r);
    ASSERT_GE(r.hold_latency_s, 0.0) << r.states;
    // The link drops the NaN positions, so the pose goes stale: within the navigator's
    // pose_timeout (0.2 s) plus one 10 Hz planning period.
    EXPECT_LE(r.hold_latency_s, 0.3) << r.states;
    // Braked: from 1 s after the loss the vehicle is at most half as fast as when it was lost
    // (the hold setpoint is the last good position; the feed-forward decays at max_accel).
    EXPECT_GT(r.speed_at_fault, 0.5) << r.behaviour;  // it was cruising, so braking is visible
    EXPECT_LT(r.max_speed_during_fault, 0.5 * r.speed_at_fault) << r.behaviour;
    EXPECT_TRUE(r.recovered) << r.outcome << " " << r.states;
  }
}

// Faults the mission flies through: clean wire, no collision, arrival.
void expect_flies_through(Fault f) {
  for (std::uint64_t seed : {1u, 2u}) {
    const FaultRun r = run(f, seed);
    expect_clean_wire(r);
    EXPECT_TRUE(r.recovered) << r.fault << " " << r.outcome << " " << r.states;
  }
}

TEST(Faults, DepthCameraDropoutFliesOnWithoutCollision) {
  expect_flies_through(Fault::DepthDropout);
}

TEST(Faults, SerialGarbageAndByteLossNeverReachTheAutopilotAsSetpoints) {
  expect_flies_through(Fault::SerialGarbage);
}

TEST(Faults, AutopilotLeavingOffboardIsNotFoughtTheVehicleHolds) {
  const FaultRun r = run(Fault::OffboardExit, 1);
  expect_clean_wire(r);
  EXPECT_TRUE(r.held) << r.behaviour;
  EXPECT_NE(r.states.find("link:Standby"), std::string::npos) << r.states;
  // Nothing re-engages after a take-over: no navigation after the switch to Standby.
  EXPECT_EQ(r.states.find("navigate", r.states.find("link:Standby")), std::string::npos) << r.states;
  EXPECT_FALSE(r.recovered);
}

TEST(Faults, ClockJumpsKeepTheSetpointsBoundedAndTheMissionGoing) {
  expect_flies_through(Fault::ClockJump);
}

// The firmware cannot brake while its node is bus-off; the VESC's own command timeout does
// (app config timeout_msec 200 ms and a brake current, car.esc_timeout_* in the fault world).
// Seed 2 used to coast into a box for the VESC default's 1 s before it stopped; both seeds
// must now stop clear of everything and drive on.
TEST(Faults, CanBusOffStopsTheCarAndItDrivesOnAfterRecovery) {
  for (std::uint64_t seed : {1u, 2u}) {
    const FaultRun r = run(Fault::CanBusOff, seed);
    expect_clean_wire(r);
    EXPECT_TRUE(r.held) << r.behaviour;  // stopped while the bus was off
    EXPECT_EQ(r.max_speed_during_fault, 0.0) << r.behaviour;
    EXPECT_TRUE(r.recovered) << "seed " << seed << ": " << r.outcome << " " << r.states;
  }
}

}  // namespace
