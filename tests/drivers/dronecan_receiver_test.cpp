// DroneCAN reassembly error paths, one by one: each broken transfer is dropped, counted under
// its own counter, and the next good transfer still comes through.
#include <gtest/gtest.h>

#include "alloc_guard.hpp"
#include "cella/drivers/dronecan.hpp"

namespace {

namespace dc = cella::drivers::dronecan;
using cella::port::CanFrame;

const dc::DataTypeEntry kTypes[] = {
    {dc::TransferKind::Message, dc::RawCommand::kId, dc::RawCommand::kSignature, dc::RawCommand::kMaxPayload},
    {dc::TransferKind::Request, dc::kGetNodeInfoId, dc::kGetNodeInfoSignature, 0},
};

struct Sender {
  dc::Publication pub{dc::TransferKind::Message, dc::RawCommand::kId, dc::RawCommand::kSignature};
  CanFrame frames[8];
  // An n-channel RawCommand from node `src`.
  std::size_t next(std::size_t channels, std::uint8_t src = 20) {
    dc::RawCommand raw;
    for (std::size_t i = 0; i < channels; ++i)
      EXPECT_TRUE(raw.cmd.push_back(static_cast<std::int16_t>(100 * i)));
    std::uint8_t payload[40];
    const std::size_t n = raw.encode(payload, sizeof payload);
    return pub.encode(src, payload, n, frames, 8);
  }
};

struct Receiver {
  dc::TransferReceiver<64, 2> rx{kTypes, 2, 10};
  dc::Transfer<64> t;
  int complete = 0;
  void feed(const CanFrame& f, cella::port::Micros now = 0) {
    cella::test::AllocationGuard guard("TransferReceiver::accept");
    if (rx.accept(f, now, t) == dc::Accept::Complete) ++complete;
  }
};

TEST(DroneCanReceiver, CorruptedPayloadFailsTheTransferCrc) {
  Sender s;
  Receiver r;
  const std::size_t k = s.next(8);
  ASSERT_EQ(k, 3u);
  s.frames[1].data[2] ^= 0x10;
  for (std::size_t i = 0; i < k; ++i) r.feed(s.frames[i]);
  EXPECT_EQ(r.complete, 0);
  EXPECT_EQ(r.rx.counters().crc_errors, 1u);
  const std::size_t k2 = s.next(8);
  for (std::size_t i = 0; i < k2; ++i) r.feed(s.frames[i]);
  EXPECT_EQ(r.complete, 1);
}

TEST(DroneCanReceiver, RepeatedFrameIsAToggleErrorAndIgnored) {
  Sender s;
  Receiver r;
  const std::size_t k = s.next(8);
  r.feed(s.frames[0]);
  r.feed(s.frames[1]);
  r.feed(s.frames[1]);  // a duplicate (CAN retransmission seen twice)
  r.feed(s.frames[2]);
  EXPECT_EQ(k, 3u);
  EXPECT_EQ(r.rx.counters().toggle_errors, 1u);
  EXPECT_EQ(r.complete, 1);  // the duplicate did not break the transfer
}

TEST(DroneCanReceiver, MissingStartFrameIsCounted) {
  Sender s;
  Receiver r;
  s.next(8);
  r.feed(s.frames[1]);
  r.feed(s.frames[2]);
  EXPECT_EQ(r.complete, 0);
  EXPECT_EQ(r.rx.counters().missed_start, 2u);
}

TEST(DroneCanReceiver, ANewTransferSupersedesAnUnfinishedOne) {
  Sender s;
  Receiver r;
  s.next(8);
  r.feed(s.frames[0]);  // the rest of this transfer is lost
  const std::size_t k = s.next(8);
  for (std::size_t i = 0; i < k; ++i) r.feed(s.frames[i]);
  EXPECT_EQ(r.complete, 1);
  EXPECT_EQ(r.t.meta.transfer_id, 1u);
}

TEST(DroneCanReceiver, StaleSessionTimesOut) {
  Sender s;
  Receiver r;
  s.next(8);
  r.feed(s.frames[0], 0);
  r.feed(s.frames[1], 2500000);  // 2.5 s later: the session is gone
  EXPECT_EQ(r.rx.counters().timed_out, 1u);
  EXPECT_EQ(r.rx.counters().missed_start, 1u);
  EXPECT_EQ(r.complete, 0);
}

TEST(DroneCanReceiver, SessionsAreBoundedAndPerSource) {
  Sender a, b, c;
  Receiver r;  // 2 sessions
  a.next(8, 21), b.next(8, 22), c.next(8, 23);
  r.feed(a.frames[0]);
  r.feed(b.frames[0]);
  r.feed(c.frames[0]);  // no room
  EXPECT_EQ(r.rx.counters().no_free_session, 1u);
  r.feed(b.frames[1]), r.feed(a.frames[1]), r.feed(b.frames[2]), r.feed(a.frames[2]);
  EXPECT_EQ(r.complete, 2);  // interleaved sources reassemble independently
}

TEST(DroneCanReceiver, TooLongATransferOverflows) {
  Receiver r;
  // 7 frames of 7 bytes: 47 payload bytes, more than RawCommand's 36.
  std::uint8_t payload[47] = {};
  dc::TransferMeta meta;
  meta.data_type_id = dc::RawCommand::kId, meta.source_node_id = 20;
  CanFrame frames[8];
  const std::size_t k =
      dc::encode_transfer(meta, dc::RawCommand::kSignature, payload, sizeof payload, frames, 8);
  ASSERT_EQ(k, 7u);
  for (std::size_t i = 0; i < k; ++i) r.feed(frames[i]);
  EXPECT_EQ(r.complete, 0);
  EXPECT_EQ(r.rx.counters().overflow, 1u);
}

TEST(DroneCanReceiver, ServiceRequestsForOtherNodesAndUnknownTypesAreRejected) {
  Receiver r;
  dc::TransferMeta meta;
  meta.kind = dc::TransferKind::Request, meta.data_type_id = dc::kGetNodeInfoId, meta.source_node_id = 20;
  meta.dest_node_id = 11;  // not us (10)
  CanFrame f[1];
  ASSERT_EQ(dc::encode_transfer(meta, dc::kGetNodeInfoSignature, nullptr, 0, f, 1), 1u);
  r.feed(f[0]);
  EXPECT_EQ(r.rx.counters().not_for_us, 1u);
  meta.dest_node_id = 10;
  ASSERT_EQ(dc::encode_transfer(meta, dc::kGetNodeInfoSignature, nullptr, 0, f, 1), 1u);
  r.feed(f[0]);
  EXPECT_EQ(r.complete, 1);
  meta.kind = dc::TransferKind::Message, meta.data_type_id = 1031;  // RPMCommand: not in the table
  ASSERT_EQ(dc::encode_transfer(meta, 0, nullptr, 0, f, 1), 1u);
  r.feed(f[0]);
  EXPECT_EQ(r.rx.counters().unknown_type, 1u);
}

TEST(DroneCanReceiver, TransferIdsWrapPerSubject) {
  Sender s;
  for (int i = 0; i < 33; ++i) s.next(2);
  EXPECT_EQ(s.pub.next_transfer_id, 1u);  // 33 transfers: 0..31, then 0
  EXPECT_EQ(s.frames[0].data[s.frames[0].dlc - 1] & 0x1F, 0);
}

TEST(DroneCanReceiver, Float16RoundsToNearestEven) {
  EXPECT_EQ(dc::float_to_half(1.0f), 0x3C00);
  EXPECT_EQ(dc::float_to_half(65504.0f), 0x7BFF);
  EXPECT_EQ(dc::float_to_half(65520.0f), 0x7C00);               // rounds up to infinity
  EXPECT_EQ(dc::float_to_half(1.0f + 1.0f / 2048.0f), 0x3C00);  // a tie: to even
  EXPECT_EQ(dc::float_to_half(1.0f + 3.0f / 2048.0f), 0x3C02);  // a tie: to even (up)
  EXPECT_EQ(dc::float_to_half(5.9604645e-8f), 0x0001);          // smallest subnormal
  EXPECT_EQ(dc::half_to_float(0x0001), 5.9604645e-8f);
  EXPECT_EQ(dc::half_to_float(0xC100), -2.5f);
  for (std::uint32_t h = 0; h < 0x7C00; ++h) {  // every finite half survives the round trip
    ASSERT_EQ(dc::float_to_half(dc::half_to_float(static_cast<std::uint16_t>(h))), h);
    ASSERT_EQ(dc::float_to_half(dc::half_to_float(static_cast<std::uint16_t>(h | 0x8000u))), h | 0x8000u);
  }
}

}  // namespace
