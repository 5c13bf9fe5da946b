#include "cella/drivers/point_feed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "alloc_guard.hpp"

namespace {

using cella::Vec3;
using cella::drivers::decode_point_feed;
using cella::drivers::encode_point_feed;
using cella::drivers::PointBatchHeader;
using cella::drivers::PointFeed;
using cella::drivers::PointFeedError;

// A datagram written byte by byte from the format table, not by the encoder:
// seq 0x01020304, timestamp 0x0000000A00000005 us, origin (1, 2, -0.5), points (4, 0, 0), (0, 0.25, 8).
std::vector<std::uint8_t> handmade() {
  return {
      'C',  'P',  'F',  '1',                                                   // magic
      0x04, 0x03, 0x02, 0x01,                                                  // sequence
      0x05, 0x00, 0x00, 0x00, 0x0A, 0x00, 0x00, 0x00,                          // timestamp_us
      0x00, 0x00, 0x80, 0x3F,                                                  // 1.0f
      0x00, 0x00, 0x00, 0x40,                                                  // 2.0f
      0x00, 0x00, 0x00, 0xBF,                                                  // -0.5f
      0x02, 0x00,                                                              // count
      0x00, 0x00,                                                              // reserved
      0x00, 0x00, 0x80, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // (4, 0, 0)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x00, 0x41,  // (0, 0.25, 8)
  };
}

TEST(PointFeed, DecodesADatagramWrittenFromTheFormatTable) {
  const auto d = handmade();
  PointBatchHeader h;
  Vec3 pts[4];
  cella::test::AllocationGuard guard("decode_point_feed");
  ASSERT_EQ(decode_point_feed(d.data(), d.size(), h, pts, 4), PointFeedError::None);
  EXPECT_EQ(h.sequence, 0x01020304u);
  EXPECT_EQ(h.timestamp_us, 0x0000000A00000005ull);
  EXPECT_EQ(h.origin, Vec3(1.0f, 2.0f, -0.5f));
  ASSERT_EQ(h.count, 2u);
  EXPECT_EQ(pts[0], Vec3(4.0f, 0.0f, 0.0f));
  EXPECT_EQ(pts[1], Vec3(0.0f, 0.25f, 8.0f));
}

TEST(PointFeed, EncoderReproducesTheHandmadeDatagram) {
  PointBatchHeader h;
  h.sequence = 0x01020304u;
  h.timestamp_us = 0x0000000A00000005ull;
  h.origin = Vec3(1.0f, 2.0f, -0.5f);
  const Vec3 pts[2] = {Vec3(4.0f, 0.0f, 0.0f), Vec3(0.0f, 0.25f, 8.0f)};
  std::uint8_t out[64];
  const std::size_t n = encode_point_feed(h, pts, 2, out, sizeof out);
  const auto want = handmade();
  ASSERT_EQ(n, want.size());
  EXPECT_EQ(std::vector<std::uint8_t>(out, out + n), want);
}

// Every rejection leaves the caller's header and points exactly as they were.
void expect_rejected(const std::vector<std::uint8_t>& d, PointFeedError want, std::size_t capacity = 4) {
  PointBatchHeader h;
  h.sequence = 777;
  h.count = 9;
  Vec3 pts[4];
  for (auto& p : pts) p = Vec3::Constant(-42.0f);
  EXPECT_EQ(decode_point_feed(d.data(), d.size(), h, pts, capacity), want);
  EXPECT_EQ(h.sequence, 777u);
  EXPECT_EQ(h.count, 9u);
  for (const auto& p : pts) EXPECT_EQ(p, Vec3::Constant(-42.0f));
}

TEST(PointFeed, RejectsMalformedDatagramsWithoutWritingAnything) {
  auto d = handmade();
  expect_rejected(std::vector<std::uint8_t>(d.begin(), d.begin() + 31), PointFeedError::TooShort);
  expect_rejected(std::vector<std::uint8_t>(PointFeed::kMaxDatagramBytes + 1, 0), PointFeedError::TooLong);
  auto bad_magic = d;
  bad_magic[3] = '2';
  expect_rejected(bad_magic, PointFeedError::BadMagic);
  auto reserved = d;
  reserved[31] = 1;
  expect_rejected(reserved, PointFeedError::BadReserved);
  auto zero = d;
  zero[28] = 0;
  expect_rejected(zero, PointFeedError::BadCount);
  expect_rejected(d, PointFeedError::BadCount, 1);  // more points than the caller can take
  auto extra = d;
  extra.push_back(0);
  expect_rejected(extra, PointFeedError::LengthMismatch);
  auto truncated = d;
  truncated.pop_back();
  expect_rejected(truncated, PointFeedError::LengthMismatch);
}

TEST(PointFeed, RejectsNanAndInfAnywhere) {
  const auto d = handmade();
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
  // Every float slot: the origin (16..27) and both points (32..55).
  for (std::size_t off : {16u, 20u, 24u, 32u, 36u, 40u, 44u, 48u, 52u}) {
    for (float f : bad) {
      auto c = d;
      std::memcpy(c.data() + off, &f, 4);
      SCOPED_TRACE(off);
      expect_rejected(c, PointFeedError::NonFinite);
    }
  }
}

TEST(PointFeed, RoundTripsRandomBatches) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-100.0f, 100.0f);
  std::vector<Vec3> pts(PointFeed::kMaxPoints), back(PointFeed::kMaxPoints);
  std::vector<std::uint8_t> buf(PointFeed::kMaxDatagramBytes);
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t n = 1 + rng() % PointFeed::kMaxPoints;
    PointBatchHeader h;
    h.sequence = static_cast<std::uint32_t>(rng());
    h.timestamp_us = (static_cast<std::uint64_t>(rng()) << 32) | rng();
    h.origin = Vec3(u(rng), u(rng), u(rng));
    for (std::size_t i = 0; i < n; ++i) pts[i] = Vec3(u(rng), u(rng), u(rng));
    const std::size_t size = encode_point_feed(h, pts.data(), n, buf.data(), buf.size());
    ASSERT_EQ(size, PointFeed::kHeaderBytes + PointFeed::kPointBytes * n);
    PointBatchHeader got;
    ASSERT_EQ(decode_point_feed(buf.data(), size, got, back.data(), back.size()), PointFeedError::None);
    EXPECT_EQ(got.sequence, h.sequence);
    EXPECT_EQ(got.timestamp_us, h.timestamp_us);
    EXPECT_EQ(got.origin, h.origin);
    ASSERT_EQ(got.count, n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(back[i], pts[i]);
  }
}

TEST(PointFeed, EncoderRefusesWhatTheDecoderWouldReject) {
  PointBatchHeader h;
  Vec3 p[1] = {Vec3(std::nanf(""), 0.0f, 0.0f)};
  std::uint8_t out[64];
  EXPECT_EQ(encode_point_feed(h, p, 1, out, sizeof out), 0u);
  p[0] = Vec3::Zero();
  EXPECT_EQ(encode_point_feed(h, p, 0, out, sizeof out), 0u);
  EXPECT_EQ(encode_point_feed(h, p, 1, out, 43), 0u);  // needs 44 bytes
  EXPECT_EQ(encode_point_feed(h, p, 1, out, 44), 44u);
}

}  // namespace
