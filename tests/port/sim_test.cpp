// port/sim: the virtual clock, the in-memory CAN bus and the byte pipes, including their fault
// injection, behave as documented and are deterministic for a seed.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "alloc_guard.hpp"
#include "cella/port/sim/sim_can_bus.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"

namespace {

using cella::port::CanFrame;
using cella::port::CanResult;
using cella::port::CanState;
using cella::port::SerialStatus;
using namespace cella::port::sim;

CanFrame frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t fill, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

bool same(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.dlc == b.dlc &&
         std::memcmp(a.data, b.data, a.dlc) == 0;
}

TEST(VirtualClock, SleepJumpsToTheDeadlineAndNeverGoesBack) {
  VirtualClock clock(100u);
  EXPECT_EQ(clock.now_us(), 100u);
  clock.sleep_until_us(2600u);
  EXPECT_EQ(clock.now_us(), 2600u);
  clock.sleep_until_us(50u);  // past deadline: returns at once
  EXPECT_EQ(clock.now_us(), 2600u);
  clock.advance_us(400u);
  EXPECT_EQ(clock.now_us(), 3000u);
  EXPECT_EQ(clock.sleeps(), 2u);
}

TEST(SimCanBus, FrameReachesEveryOtherNodeButNotItsSender) {
  VirtualClock clock;
  SimCanBus<3, 4> bus(clock);
  cella::test::AllocationGuard guard("sim CAN send/receive");
  const CanFrame sent = frame(0x1ABCDEF0u, 8, 0x10, true);
  ASSERT_EQ(bus.node(0).send(sent), CanResult::Ok);
  CanFrame got;
  for (std::size_t n : {1u, 2u}) {
    ASSERT_EQ(bus.node(n).receive(got), CanResult::Ok) << n;
    EXPECT_TRUE(same(got, sent));
    EXPECT_EQ(bus.node(n).receive(got), CanResult::WouldBlock);
    EXPECT_EQ(bus.node(n).counters().received, 1u);
  }
  EXPECT_EQ(bus.node(0).receive(got), CanResult::WouldBlock);
  EXPECT_EQ(bus.node(0).counters().sent, 1u);
}

TEST(SimCanBus, RejectsInvalidFramesAndSendsNothing) {
  VirtualClock clock;
  SimCanBus<2, 4> bus(clock);
  EXPECT_EQ(bus.node(0).send(frame(0x800u, 1, 0)), CanResult::InvalidFrame);  // 12-bit id, standard
  CanFrame long_frame = frame(0x10u, 8, 0);
  long_frame.dlc = 9;
  EXPECT_EQ(bus.node(0).send(long_frame), CanResult::InvalidFrame);
  EXPECT_EQ(bus.node(0).counters().sent, 0u);
  EXPECT_EQ(bus.stats().frames, 0u);
}

TEST(SimCanBus, FullReceiveQueueDropsAndCounts) {
  VirtualClock clock;
  SimCanBus<2, 3> bus(clock);
  for (std::uint8_t i = 0; i < 5; ++i) ASSERT_EQ(bus.node(0).send(frame(i, 1, i)), CanResult::Ok);
  EXPECT_EQ(bus.node(1).counters().dropped, 2u);
  CanFrame got;
  for (std::uint32_t i = 0; i < 3; ++i) {  // FIFO: the first three survive
    ASSERT_EQ(bus.node(1).receive(got), CanResult::Ok);
    EXPECT_EQ(got.id, i);
  }
  EXPECT_EQ(bus.node(1).receive(got), CanResult::WouldBlock);
}

TEST(SimCanBus, DelayHoldsFramesUntilTheClockReachesThem) {
  VirtualClock clock;
  SimCanBus<2, 4> bus(clock);
  bus.set_faults({0u, 0u, 500u});
  ASSERT_EQ(bus.node(0).send(frame(0x42u, 2, 7)), CanResult::Ok);
  CanFrame got;
  clock.advance_us(499u);
  EXPECT_EQ(bus.node(1).receive(got), CanResult::WouldBlock);
  clock.advance_us(1u);
  EXPECT_EQ(bus.node(1).receive(got), CanResult::Ok);
  EXPECT_EQ(got.id, 0x42u);
}

TEST(SimCanBus, DropNextLosesExactlyThatManyFrames) {
  VirtualClock clock;
  SimCanBus<2, 8> bus(clock);
  bus.drop_next(2);
  for (std::uint8_t i = 0; i < 4; ++i) ASSERT_EQ(bus.node(0).send(frame(i, 0, 0)), CanResult::Ok);
  CanFrame got;
  ASSERT_EQ(bus.node(1).receive(got), CanResult::Ok);
  EXPECT_EQ(got.id, 2u);
  EXPECT_EQ(bus.stats().dropped, 2u);
}

TEST(SimCanBus, DropAndCorruptRatesMatchTheSettingAndRepeatForASeed) {
  auto run = [](std::uint64_t seed, std::uint32_t* received, std::uint32_t* corrupted_seen) {
    VirtualClock clock;
    SimCanBus<2, 4> bus(clock, seed);
    bus.set_faults({100000u, 200000u, 0u});  // 10 % dropped, 20 % corrupted
    *received = 0;
    *corrupted_seen = 0;
    for (std::uint32_t i = 0; i < 10000; ++i) {
      const CanFrame sent = frame(0x100u, 8, static_cast<std::uint8_t>(i));
      EXPECT_EQ(bus.node(0).send(sent), CanResult::Ok);
      CanFrame got;
      if (bus.node(1).receive(got) == CanResult::Ok) {
        ++*received;
        if (!same(got, sent)) ++*corrupted_seen;
        // A corruption is exactly one flipped bit.
        int bits = 0;
        for (int b = 0; b < 8; ++b)
          bits += __builtin_popcount(static_cast<unsigned>(got.data[b] ^ sent.data[b]));
        EXPECT_LE(bits, 1);
      }
    }
    EXPECT_EQ(bus.stats().dropped + *received, 10000u);
  };
  std::uint32_t r1, c1, r2, c2, r3, c3;
  run(7u, &r1, &c1);
  run(7u, &r2, &c2);
  run(8u, &r3, &c3);
  EXPECT_EQ(r1, r2);
  EXPECT_EQ(c1, c2);
  EXPECT_NE(r1 * 100000u + c1, r3 * 100000u + c3);  // another seed, other faults
  EXPECT_NEAR(static_cast<double>(r1), 9000.0, 300.0);
  EXPECT_NEAR(static_cast<double>(c1) / r1, 0.2, 0.02);
}

TEST(SimCanBus, BusOffNodeNeitherSendsNorReceivesUntilRecovered) {
  VirtualClock clock;
  SimCanBus<3, 4> bus(clock);
  ASSERT_EQ(bus.node(0).send(frame(1, 0, 0)), CanResult::Ok);  // queued at node 1, then flushed
  bus.set_state(1, CanState::BusOff);
  EXPECT_EQ(bus.node(1).state(), CanState::BusOff);
  EXPECT_EQ(bus.node(1).send(frame(2, 0, 0)), CanResult::BusOff);
  EXPECT_EQ(bus.node(0).send(frame(3, 0, 0)), CanResult::Ok);
  CanFrame got;
  EXPECT_EQ(bus.node(1).receive(got), CanResult::WouldBlock);
  EXPECT_EQ(bus.node(1).counters().dropped, 2u);  // the flushed frame and the refused send
  EXPECT_EQ(bus.node(1).counters().errors, 1u);
  ASSERT_EQ(bus.node(2).receive(got), CanResult::Ok);  // others unaffected
  bus.set_state(1, CanState::ErrorActive);
  EXPECT_EQ(bus.node(1).send(frame(4, 0, 0)), CanResult::Ok);
  bus.set_state(1, CanState::Down);
  EXPECT_EQ(bus.node(1).receive(got), CanResult::Down);
  EXPECT_EQ(bus.node(1).send(frame(4, 0, 0)), CanResult::Down);
}

TEST(SimCanBus, FilterPassesOnlyMatchingIdsAndFormat) {
  VirtualClock clock;
  SimCanBus<2, 8> bus(clock);
  CanFilter filter;
  filter.id = 0x120u;
  filter.mask = 0x7F0u;
  filter.extended = false;
  filter.any_format = false;
  bus.node(1).set_filter(filter);
  ASSERT_EQ(bus.node(0).send(frame(0x123u, 0, 0)), CanResult::Ok);
  ASSERT_EQ(bus.node(0).send(frame(0x133u, 0, 0)), CanResult::Ok);
  ASSERT_EQ(bus.node(0).send(frame(0x123u, 0, 0, true)), CanResult::Ok);
  CanFrame got;
  ASSERT_EQ(bus.node(1).receive(got), CanResult::Ok);
  EXPECT_EQ(got.id, 0x123u);
  EXPECT_FALSE(got.extended);
  EXPECT_EQ(bus.node(1).receive(got), CanResult::WouldBlock);
}

TEST(SimSerialLink, BytesFlowBothWaysAndPartialWritesAreCounted) {
  VirtualClock clock;
  SimSerialLink<16> link(clock);
  cella::test::AllocationGuard guard("sim serial");
  std::uint8_t data[24];
  for (std::uint8_t i = 0; i < 24; ++i) data[i] = i;
  auto io = link.a().write(data, 24);
  EXPECT_EQ(io.status, SerialStatus::Ok);
  EXPECT_EQ(io.bytes, 16u);  // ring full: partial write
  EXPECT_EQ(link.a().counters().partial_writes, 1u);
  std::uint8_t out[32];
  io = link.b().read(out, 10);
  ASSERT_EQ(io.bytes, 10u);
  io = link.b().read(out + 10, 32);
  ASSERT_EQ(io.bytes, 6u);
  for (std::uint8_t i = 0; i < 16; ++i) EXPECT_EQ(out[i], i);
  io = link.b().write(data, 3);
  ASSERT_EQ(io.bytes, 3u);
  io = link.a().read(out, 32);
  EXPECT_EQ(io.bytes, 3u);
  EXPECT_EQ(link.b().counters().bytes_read, 16u);
}

TEST(SimSerialLink, DelayHoldsBytesBack) {
  VirtualClock clock;
  SimSerialLink<64> link(clock);
  SerialFaults faults;
  faults.delay_us = 1000u;
  link.a_to_b().set_faults(faults);
  const std::uint8_t msg[3] = {1, 2, 3};
  ASSERT_EQ(link.a().write(msg, 3).bytes, 3u);
  std::uint8_t out[8];
  clock.advance_us(999u);
  EXPECT_EQ(link.b().read(out, 8).bytes, 0u);
  clock.advance_us(1u);
  EXPECT_EQ(link.b().read(out, 8).bytes, 3u);
}

TEST(SimSerialLink, LossGarbageAndCorruptionFollowTheSeed) {
  auto run = [](std::uint64_t seed, std::uint8_t* out, std::size_t cap, SerialLinkStats* stats) {
    VirtualClock clock;
    SimSerialLink<4096> link(clock, seed);
    SerialFaults f;
    f.loss_ppm = 50000u;      // 5 %
    f.corrupt_ppm = 10000u;   // 1 %
    f.garbage_ppm = 100000u;  // 10 % of writes
    f.garbage_max = 4u;
    link.a_to_b().set_faults(f);
    std::uint8_t block[10];
    for (int w = 0; w < 200; ++w) {
      for (std::uint8_t i = 0; i < 10; ++i) block[i] = static_cast<std::uint8_t>(w + i);
      EXPECT_EQ(link.a().write(block, 10).bytes, 10u);
    }
    *stats = link.a_to_b().stats();
    return link.b().read(out, cap).bytes;
  };
  std::uint8_t out1[4096], out2[4096];
  SerialLinkStats s1, s2;
  const std::size_t n1 = run(3u, out1, sizeof out1, &s1);
  const std::size_t n2 = run(3u, out2, sizeof out2, &s2);
  ASSERT_EQ(n1, n2);
  EXPECT_EQ(std::memcmp(out1, out2, n1), 0);
  EXPECT_EQ(s1.bytes_in, 2000u);
  EXPECT_EQ(n1, 2000u - s1.lost + s1.garbage_bytes);
  EXPECT_GT(s1.lost, 50u);
  EXPECT_LT(s1.lost, 160u);
  EXPECT_GT(s1.garbage_bursts, 5u);
  EXPECT_LE(s1.garbage_bytes, 4u * s1.garbage_bursts);
  EXPECT_GT(s1.corrupted, 5u);
}

TEST(SimSerialLink, ClosedPeerIsSeenAfterDraining) {
  VirtualClock clock;
  SimSerialLink<16> link(clock);
  const std::uint8_t msg[2] = {9, 8};
  ASSERT_EQ(link.a().write(msg, 2).bytes, 2u);
  link.a().close();
  std::uint8_t out[4];
  auto io = link.b().read(out, 4);
  EXPECT_EQ(io.status, SerialStatus::Ok);
  EXPECT_EQ(io.bytes, 2u);
  io = link.b().read(out, 4);
  EXPECT_EQ(io.status, SerialStatus::Closed);
  EXPECT_EQ(link.b().write(msg, 2).status, SerialStatus::Closed);
}

}  // namespace
