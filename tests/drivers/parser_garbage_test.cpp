// 1 MiB of random bytes into each parser: nothing crashes, no frame with a bad CRC is
// accepted, and the counters add up. Then real frames mixed into the garbage are all found
// byte-identical (the parser resynchronises), and every accepted frame is one we sent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/drivers/crc16.hpp"
#include "cella/drivers/dronecan.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/vesc.hpp"

namespace {

namespace mav = cella::drivers::mavlink;
namespace dc = cella::drivers::dronecan;
constexpr std::size_t kMiB = 1u << 20;

std::vector<std::uint8_t> random_bytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

// An independent CRC check (bitwise, reflected poly 0x8408) of an accepted frame.
bool crc_ok(const mav::Frame& f) {
  std::uint8_t wire[mav::kMaxFrameLen];
  const std::size_t n = f.to_wire(wire, sizeof wire);
  const mav::MessageInfo* info = mav::find_message_info(f.msgid);
  if (info == nullptr) return false;
  std::uint16_t crc = 0xFFFF;
  auto acc = [&](std::uint8_t b) {
    crc ^= b;
    for (int i = 0; i < 8; ++i)
      crc =
          (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408) : static_cast<std::uint16_t>(crc >> 1);
  };
  for (std::size_t i = 1; i < mav::kHeaderLen + f.len; ++i) acc(wire[i]);
  acc(info->crc_extra);
  (void)n;
  return crc == f.checksum;
}

TEST(ParserGarbage, MavlinkRandomMiB) {
  const auto bytes = random_bytes(kMiB, 1234);
  auto parser = std::make_unique<mav::Parser>();
  std::size_t frames = 0, unknown = 0, bad = 0;
  {
    cella::test::AllocationGuard guard("mavlink parser on garbage");
    for (std::size_t off = 0; off < bytes.size(); off += 997) {  // odd chunking
      const std::size_t n = std::min<std::size_t>(997, bytes.size() - off);
      parser->push(bytes.data() + off, n, [&](const mav::Frame& f, mav::ParseResult r) {
        if (r == mav::ParseResult::Frame) {
          ++frames;
          if (!crc_ok(f)) ++bad;
        } else {
          ++unknown;
        }
      });
    }
  }
  const auto& c = parser->counters();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(c.bytes_in, kMiB);
  EXPECT_EQ(c.bytes_in, c.frame_bytes + c.skipped_bytes + c.discarded_bytes + parser->buffered());
  EXPECT_EQ(c.frames_ok, frames);
  EXPECT_EQ(c.unknown_msgid, unknown);
  // About 1 byte in 256 is 0xFD; most of those fail on flags, unknown id or CRC.
  EXPECT_GT(c.bad_incompat_flags + c.unknown_msgid + c.crc_errors, 3000u);
  EXPECT_LE(c.crc_errors + c.bad_incompat_flags, c.discarded_bytes);
  RecordProperty("bad_incompat", static_cast<int>(c.bad_incompat_flags));
  RecordProperty("unknown", static_cast<int>(c.unknown_msgid));
  RecordProperty("crc_errors", static_cast<int>(c.crc_errors));
}

TEST(ParserGarbage, MavlinkFindsEveryFrameHiddenInGarbage) {
  std::mt19937 rng(99);
  std::vector<std::uint8_t> stream;
  std::vector<std::vector<std::uint8_t>> sent;
  std::uint8_t seq = 0;
  while (stream.size() < kMiB) {
    // Garbage that never contains 0xFD, so no false start can swallow the next frame by length.
    const std::size_t g = rng() % 64;
    for (std::size_t i = 0; i < g; ++i) {
      std::uint8_t b = static_cast<std::uint8_t>(rng());
      stream.push_back(b == mav::kStx ? 0 : b);
    }
    mav::SetPositionTargetLocalNed m;
    m.x = static_cast<float>(rng() % 1000), m.type_mask = static_cast<std::uint16_t>(rng());
    m.target_system = 1;
    mav::FrameHeader h;
    h.seq = seq++;
    std::uint8_t buf[mav::kMaxFrameLen];
    const std::size_t n = mav::encode_message(h, m, buf, sizeof buf);
    // A 0xFD inside a frame is a false start when the parser rescans a corrupted copy; with
    // a random id it is passed over by length, by design, and could hide the next frame.
    if (std::find(buf + 1, buf + n, mav::kStx) != buf + n) continue;
    sent.emplace_back(buf, buf + n);
    stream.insert(stream.end(), buf, buf + n);
    // A corrupted copy too: must be rejected, and must not hide the next frame.
    std::vector<std::uint8_t> bad(buf, buf + n);
    const std::size_t at = 12 + rng() % (n - 12);
    do {
      bad[at] = static_cast<std::uint8_t>(rng());
    } while (bad[at] == buf[at] || bad[at] == mav::kStx);
    stream.insert(stream.end(), bad.begin(), bad.end());
  }
  auto parser = std::make_unique<mav::Parser>();
  std::vector<std::vector<std::uint8_t>> got;
  got.reserve(sent.size() + 16);
  std::uint8_t wire[mav::kMaxFrameLen];
  parser->push(stream.data(), stream.size(), [&](const mav::Frame& f, mav::ParseResult r) {
    ASSERT_EQ(r, mav::ParseResult::Frame);
    const std::size_t n = f.to_wire(wire, sizeof wire);
    got.emplace_back(wire, wire + n);
  });
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) ASSERT_EQ(got[i], sent[i]) << i;
  const auto& c = parser->counters();
  EXPECT_EQ(c.crc_errors, sent.size());  // one per corrupted copy (a flipped CRC byte included)
  EXPECT_EQ(c.bytes_in, c.frame_bytes + c.skipped_bytes + c.discarded_bytes + parser->buffered());
}

TEST(ParserGarbage, MavlinkSignedAndUnknownFramesKeepSync) {
  // signed HEARTBEAT, unknown id 9999, truncated COMMAND_ACK, all back to back.
  std::vector<std::uint8_t> s;
  mav::Heartbeat hb;
  hb.type = 2;
  std::uint8_t buf[mav::kMaxFrameLen];
  std::size_t n = mav::encode_message(mav::FrameHeader{}, hb, buf, sizeof buf);
  buf[2] = mav::kIncompatSigned;  // the CRC covers this byte: recompute by re-encoding below
  {
    std::uint8_t payload[9];
    mav::pack_message(hb, payload);
    std::vector<std::uint8_t> f(buf, buf + 10);
    f.insert(f.end(), payload, payload + 9);
    std::uint16_t crc = 0xFFFF;
    for (std::size_t i = 1; i < f.size(); ++i) crc = cella::drivers::crc16_mcrf4xx_step(crc, f[i]);
    crc = cella::drivers::crc16_mcrf4xx_step(crc, mav::Heartbeat::kCrcExtra);
    f.push_back(static_cast<std::uint8_t>(crc));
    f.push_back(static_cast<std::uint8_t>(crc >> 8));
    for (int i = 0; i < 13; ++i)
      f.push_back(static_cast<std::uint8_t>(0xFD));  // a signature full of STX bytes
    s.insert(s.end(), f.begin(), f.end());
  }
  const std::uint8_t unknown[] = {0xFD, 3, 0, 0, 0, 1, 1, 0x0F, 0x27, 0, 0xFD, 0xFD, 0xFD, 0x12, 0x34};
  s.insert(s.end(), unknown, unknown + sizeof unknown);
  mav::CommandAck ack;
  ack.command = 400;
  n = mav::encode_message(mav::FrameHeader{}, ack, buf, sizeof buf);
  ASSERT_EQ(n, 14u);  // truncated to 2 payload bytes
  s.insert(s.end(), buf, buf + n);
  mav::Parser p;
  std::vector<std::uint32_t> ids;
  std::vector<bool> signed_;
  p.push(s.data(), s.size(), [&](const mav::Frame& f, mav::ParseResult) {
    ids.push_back(f.msgid);
    signed_.push_back(f.is_signed());
  });
  ASSERT_EQ(ids, (std::vector<std::uint32_t>{0, 9999, 77}));
  EXPECT_TRUE(signed_[0]);
  EXPECT_EQ(p.counters().signed_frames, 1u);
  EXPECT_EQ(p.counters().unknown_msgid, 1u);
  EXPECT_EQ(p.counters().crc_errors, 0u);
  EXPECT_EQ(p.counters().discarded_bytes, 0u);
  mav::Frame f;
  EXPECT_EQ(p.next(f), mav::ParseResult::NeedMore);
}

TEST(ParserGarbage, VescStatusRandomFrames) {
  const auto bytes = random_bytes(kMiB, 77);
  std::size_t ok = 0, refused = 0;
  cella::test::AllocationGuard guard("vesc decode");
  for (std::size_t off = 0; off + 13 <= bytes.size(); off += 13) {
    cella::port::CanFrame f;
    f.extended = (bytes[off] & 1) != 0;
    // Ids concentrated on the status packet range so decoding is exercised, not just refused.
    f.id = (static_cast<std::uint32_t>(bytes[off + 1] % 64) << 8) | bytes[off + 2];
    f.dlc = static_cast<std::uint8_t>(bytes[off + 3] % 9);
    for (int i = 0; i < 8; ++i) f.data[i] = bytes[off + 4 + static_cast<std::size_t>(i)];
    const auto r = cella::drivers::vesc::decode_status(f);
    if (r) {
      ++ok;
      const auto p = static_cast<std::uint32_t>(r.value().packet);
      EXPECT_EQ(f.id >> 8, p);
      EXPECT_TRUE(f.extended);
      EXPECT_EQ(f.dlc, 8);
      EXPECT_TRUE(std::isfinite(r.value().erpm) && std::isfinite(r.value().current_a) &&
                  std::isfinite(r.value().ppm));
    } else {
      ++refused;
    }
  }
  EXPECT_EQ(ok + refused, kMiB / 13);
  EXPECT_GT(ok, 100u);
}

TEST(ParserGarbage, DroneCanRandomFrames) {
  const auto bytes = random_bytes(kMiB, 4242);
  static const dc::DataTypeEntry types[] = {
      {dc::TransferKind::Message, dc::EscStatus::kId, dc::EscStatus::kSignature, dc::EscStatus::kMaxPayload},
      {dc::TransferKind::Message, dc::RawCommand::kId, dc::RawCommand::kSignature,
       dc::RawCommand::kMaxPayload},
  };
  auto rx = std::make_unique<dc::TransferReceiver<64, 4>>(types, 2, 10);
  dc::Transfer<64> t;
  std::size_t complete = 0, multi_ok = 0, frames = 0;
  {
    cella::test::AllocationGuard guard("dronecan receive on garbage");
    for (std::size_t off = 0; off + 11 <= bytes.size(); off += 11) {
      cella::port::CanFrame f;
      f.extended = true;
      // A few sources and ids so sessions really start, continue and collide.
      const std::uint32_t dtid = (bytes[off] & 1) ? dc::EscStatus::kId : dc::RawCommand::kId;
      f.id = (16u << 24) | (dtid << 8) | (1u + bytes[off + 1] % 3u);
      f.dlc = static_cast<std::uint8_t>(1 + bytes[off + 2] % 8);
      for (int i = 0; i < 8; ++i) f.data[i] = bytes[off + 3 + static_cast<std::size_t>(i)];
      ++frames;
      if (rx->accept(f, off, t) == dc::Accept::Complete) {
        ++complete;
        if (t.len > 7) ++multi_ok;
      }
    }
  }
  const auto& c = rx->counters();
  EXPECT_EQ(c.frames, frames);
  EXPECT_EQ(c.transfers, complete);
  // Random multi-frame transfers pass the 16-bit CRC about once in 65536 attempts: a few at most.
  EXPECT_LE(multi_ok, 3u);
  EXPECT_GT(c.crc_errors + c.missed_start + c.toggle_errors + c.malformed + c.overflow, frames / 4);
}

}  // namespace
