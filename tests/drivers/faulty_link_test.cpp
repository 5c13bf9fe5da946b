// The offboard link over port/sim's faulty serial link (bit flips, lost bytes, garbage
// bursts, latency, all seeded): the handshake still completes, the parsers on both sides
// count the damage, and no corrupted setpoint ever reaches the autopilot.
#include <gtest/gtest.h>

#include <memory>

#include "alloc_guard.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"
#include "sim_px4.hpp"

namespace {

using namespace cella::drivers;
using cella::port::sim::SerialFaults;

TEST(FaultyLink, OffboardHandshakeSurvivesANoisySerialLine) {
  cella::port::sim::VirtualClock clock;
  auto wire = std::make_unique<cella::port::sim::SimSerialLink<16384>>(clock, 7);
  SerialFaults faults;
  faults.corrupt_ppm = 2000;   // 0.2 % of bytes get a bit flipped
  faults.loss_ppm = 1000;      // 0.1 % lost
  faults.garbage_ppm = 20000;  // 2 % of writes preceded by garbage
  faults.garbage_max = 16;
  faults.delay_us = 3000;
  wire->a_to_b().set_faults(faults);
  wire->b_to_a().set_faults(faults);

  OffboardConfig cfg;
  OffboardLink link(wire->a(), clock, cfg);
  cella::test::SimPx4 ap(wire->b(), AutopilotProfile::Px4);
  ap.expect_target = true;
  ap.want.x = 2.0f, ap.want.y = 1.0f, ap.want.z = -3.0f;  // the ENU target below, in NED
  SetpointEnu sp;
  sp.value = cella::Vec3(1.0f, 2.0f, 3.0f);
  link.engage();
  while (clock.now_us() < 20000000) {
    clock.advance_us(10000);
    ap.step(clock.now_us());
    cella::test::AllocationGuard guard("OffboardLink over a faulty link");
    link.set_setpoint(sp);
    link.poll();
  }
  EXPECT_EQ(link.state(), LinkState::Active);
  // The damage was real and was caught by the CRC on our side ...
  EXPECT_GT(wire->b_to_a().stats().corrupted, 0u);
  EXPECT_GT(wire->b_to_a().stats().garbage_bursts, 0u);
  const auto& pc = link.parser_counters();
  EXPECT_GT(pc.crc_errors + pc.discarded_bytes, 0u);
  EXPECT_GT(pc.frames_ok, 150u);  // 20 heartbeats + 200 positions sent, some damaged
  // ... and on the autopilot's: every setpoint it accepted is exactly what we sent.
  ASSERT_GT(ap.setpoint_times.size(), 300u);
  EXPECT_FLOAT_EQ(ap.last_sp.x, 2.0f);
  EXPECT_FLOAT_EQ(ap.last_sp.y, 1.0f);
  EXPECT_FLOAT_EQ(ap.last_sp.z, -3.0f);
  EXPECT_EQ(ap.bad_setpoints, 0);
  RecordProperty("crc_errors", static_cast<int>(pc.crc_errors));
  RecordProperty("mode_attempts", static_cast<int>(link.counters().mode_attempts));
}

}  // namespace
