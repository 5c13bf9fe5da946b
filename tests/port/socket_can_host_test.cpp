// SocketCan outside a CAN-capable kernel (this host has no PF_CAN): opening fails with a clear
// error and leaves a closed bus that reports Down and never re-opens anything. The real
// SocketCAN behaviour is tested in an emulated kernel (tests/socketcan, label socketcan).
#include <gtest/gtest.h>

#include "cella/port/linux/socket_can.hpp"

namespace {

using cella::port::CanFrame;
using cella::port::CanResult;
using cella::port::CanState;
using cella::port::linux_port::CanOpenError;
using cella::port::linux_port::SocketCan;

TEST(SocketCanHost, BadNamesAndFilterCountsAreRefused) {
  SocketCan bus;
  EXPECT_EQ(bus.open(""), CanOpenError::BadName);
  EXPECT_EQ(bus.open(nullptr), CanOpenError::BadName);
  EXPECT_EQ(bus.open("sixteen-chars-00"), CanOpenError::BadName);  // IFNAMSIZ - 1 is 15
  cella::port::CanFilter filters[SocketCan::kMaxFilters + 1];
  EXPECT_EQ(bus.open("vcan0", filters, SocketCan::kMaxFilters + 1), CanOpenError::TooManyFilters);
  EXPECT_FALSE(bus.is_open());
}

TEST(SocketCanHost, AMissingInterfaceLeavesAClosedBusThatReportsDown) {
  SocketCan bus;
  const CanOpenError e = bus.open("cellanone0");
  // SocketFailed without PF_CAN (this host), NoSuchDevice on a kernel with CAN.
  EXPECT_TRUE(e == CanOpenError::SocketFailed || e == CanOpenError::NoSuchDevice);
  EXPECT_FALSE(bus.is_open());
  EXPECT_EQ(bus.state(), CanState::Down);
  CanFrame f;
  f.id = 0x10u;
  EXPECT_EQ(bus.send(f), CanResult::Down);
  EXPECT_EQ(bus.receive(f), CanResult::Down);
  f.id = 0x800u;
  EXPECT_EQ(bus.send(f), CanResult::InvalidFrame);
  EXPECT_EQ(bus.counters().sent, 0u);
  EXPECT_EQ(bus.link_stats().reopens, 0u);
}

}  // namespace
