#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "../drivers/mini_json.hpp"
#include "alloc_guard.hpp"
#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_signing.hpp"
#include "cella/drivers/sha256.hpp"

namespace {

using namespace cella::drivers;

// The hex functions of the driver tests' JSON reader.
std::string hex(const std::uint8_t* p, std::size_t n) {
  return cella::test::to_hex(p, n);
}
std::vector<std::uint8_t> unhex(const std::string& s) {
  return cella::test::from_hex(s);
}

std::string sha(const std::string& msg) {
  Sha256 h;
  h.update(reinterpret_cast<const std::uint8_t*>(msg.data()), msg.size());
  std::uint8_t out[32];
  h.finish(out);
  return hex(out, 32);
}

// FIPS 180-2 appendix B / NIST example values.
TEST(Sha256, MatchesTheStandardsExamples) {
  EXPECT_EQ(sha(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, SplitUpdatesGiveTheSameDigest) {
  std::string msg;
  for (int i = 0; i < 300; ++i) msg += static_cast<char>('a' + i % 26);
  const std::string whole = sha(msg);
  for (std::size_t cut : {0u, 1u, 55u, 56u, 63u, 64u, 65u, 200u, 299u}) {
    Sha256 h;
    h.update(reinterpret_cast<const std::uint8_t*>(msg.data()), cut);
    h.update(reinterpret_cast<const std::uint8_t*>(msg.data()) + cut, msg.size() - cut);
    std::uint8_t out[32];
    h.finish(out);
    EXPECT_EQ(hex(out, 32), whole) << "cut at " << cut;
  }
}

// The heartbeat_companion frame of shared/protocol-vectors/mavlink2.json with the signed flag
// set; key 00 01 .. 1f, link 3, timestamp 0x0123456789ab. Expected trailer computed
// independently with Python's hashlib:
//   sha256(key + frame + bytes([3]) + ts.to_bytes(6, 'little')).digest()[:6]
const char* kFrame = "fd0901000001bf000000000000001208000403aec6";
const char* kTrailer = "03ab8967452301433864a96acd";

MavlinkSigningKey test_key() {
  MavlinkSigningKey k;
  for (std::uint8_t i = 0; i < 32; ++i) k.bytes[i] = i;
  return k;
}

std::vector<std::uint8_t> signed_frame(std::uint64_t ts, std::uint8_t link = 3, std::uint8_t sysid = 1) {
  auto f = unhex(kFrame);
  f[5] = sysid;
  std::uint8_t t[13];
  mavlink_sign(test_key(), f.data(), f.size(), link, ts, t);
  f.insert(f.end(), t, t + 13);
  return f;
}

TEST(MavlinkSigning, TrailerMatchesAnIndependentSigner) {
  const auto f = unhex(kFrame);
  std::uint8_t t[13];
  {
    cella::test::AllocationGuard guard("mavlink_sign");
    mavlink_sign(test_key(), f.data(), f.size(), 3, 0x0123456789ABull, t);
  }
  EXPECT_EQ(hex(t, 13), kTrailer);
}

TEST(MavlinkSigning, VerifierAcceptsGoodFramesAndRejectsTamperedOnes) {
  MavlinkSignatureVerifier<4> v(test_key());
  auto good = signed_frame(1000);
  {
    cella::test::AllocationGuard guard("verify");
    EXPECT_EQ(v.verify(good.data(), good.size()), SignatureCheck::Ok);
  }
  EXPECT_EQ(v.local_timestamp(), 1000u);

  auto payload = signed_frame(1001);
  payload[12] ^= 0x01;  // a flipped payload bit
  EXPECT_EQ(v.verify(payload.data(), payload.size()), SignatureCheck::BadSignature);
  auto sig = signed_frame(1002);
  sig.back() ^= 0x80;  // a flipped signature bit
  EXPECT_EQ(v.verify(sig.data(), sig.size()), SignatureCheck::BadSignature);

  MavlinkSigningKey other = test_key();
  other.bytes[0] = 0xFF;
  MavlinkSignatureVerifier<4> wrong_key(other);
  auto fresh = signed_frame(5000);
  EXPECT_EQ(wrong_key.verify(fresh.data(), fresh.size()), SignatureCheck::BadSignature);

  auto plain = unhex("fd0900000001bf000000000000001208000403aec6");
  EXPECT_EQ(v.verify(plain.data(), plain.size()), SignatureCheck::Unsigned);
  EXPECT_EQ(v.verify(good.data(), good.size() - 1), SignatureCheck::Malformed);

  const auto& c = v.counters();
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.bad_signature, 2u);
  EXPECT_EQ(c.unsigned_frames, 1u);
  EXPECT_EQ(c.malformed, 1u);
}

TEST(MavlinkSigning, ReplaysAndStaleStreamsAreRejected) {
  MavlinkSignatureVerifier<2> v(test_key());
  auto a = signed_frame(10'000'000);
  ASSERT_EQ(v.verify(a.data(), a.size()), SignatureCheck::Ok);
  EXPECT_EQ(v.verify(a.data(), a.size()), SignatureCheck::Replayed);  // the same frame again
  auto older = signed_frame(9'999'999);
  EXPECT_EQ(v.verify(older.data(), older.size()), SignatureCheck::Replayed);
  auto newer = signed_frame(10'000'001);
  EXPECT_EQ(v.verify(newer.data(), newer.size()), SignatureCheck::Ok);

  // A new stream (other link id) more than a minute behind the local clock is refused...
  auto stale = signed_frame(10'000'001 - MavlinkSignature::kMaxAgeUnits - 1, 7);
  EXPECT_EQ(v.verify(stale.data(), stale.size()), SignatureCheck::TooOld);
  // ...but one within the minute is accepted and gets its own replay window.
  auto recent = signed_frame(10'000'001 - 100, 7);
  EXPECT_EQ(v.verify(recent.data(), recent.size()), SignatureCheck::Ok);
  // Both slots are in use now: a third stream cannot be tracked, so it is refused.
  auto third = signed_frame(10'000'005, 3, 42);
  EXPECT_EQ(v.verify(third.data(), third.size()), SignatureCheck::TableFull);
  EXPECT_EQ(v.counters().replayed, 2u);
  EXPECT_EQ(v.counters().too_old, 1u);
  EXPECT_EQ(v.counters().table_full, 1u);
}

}  // namespace

namespace {

using namespace cella::drivers;

// A frame our encoder signs is accepted by our parser (CRC over the signed flag) and its wire
// bytes verify; the same frame under another key does not.
TEST(MavlinkSigning, EncoderSignsFramesTheParserAndVerifierAccept) {
  MavlinkSigningKey key;
  for (std::uint8_t i = 0; i < 32; ++i) key.bytes[i] = static_cast<std::uint8_t>(0xA0u + i);
  mavlink::SigningContext ctx{&key, 2, 123456789};
  const std::uint8_t payload[9] = {0, 0, 0, 0, 18, 8, 0, 4, 3};  // HEARTBEAT, companion
  std::uint8_t out[mavlink::kMaxFrameLen];
  mavlink::FrameHeader h;
  std::size_t n = 0;
  {
    cella::test::AllocationGuard guard("signed encode");
    n = mavlink::encode_frame(h, 0, payload, sizeof payload, out, sizeof out, &ctx);
  }
  ASSERT_EQ(n, 10u + 9u + 2u + 13u);
  EXPECT_EQ(out[2] & mavlink::kIncompatSigned, mavlink::kIncompatSigned);

  mavlink::Parser parser;
  int frames = 0;
  std::uint8_t wire[mavlink::kMaxFrameLen];
  std::size_t wire_len = 0;
  parser.push(out, n, [&](const mavlink::Frame& f, mavlink::ParseResult r) {
    ASSERT_EQ(r, mavlink::ParseResult::Frame);
    EXPECT_TRUE(f.is_signed());
    wire_len = f.to_wire(wire, sizeof wire);
    ++frames;
  });
  ASSERT_EQ(frames, 1);
  EXPECT_EQ(parser.counters().crc_errors, 0u);
  EXPECT_EQ(parser.counters().signed_frames, 1u);

  MavlinkSignatureVerifier<2> ok(key);
  EXPECT_EQ(ok.verify(wire, wire_len), SignatureCheck::Ok);
  MavlinkSigningKey other = key;
  other.bytes[31] ^= 1;
  MavlinkSignatureVerifier<2> bad(other);
  EXPECT_EQ(bad.verify(wire, wire_len), SignatureCheck::BadSignature);

  // The unsigned encoding of the same message is 13 bytes shorter and has the flag clear.
  const std::size_t plain = mavlink::encode_frame(h, 0, payload, sizeof payload, out, sizeof out);
  EXPECT_EQ(plain, n - 13u);
  EXPECT_EQ(out[2], 0u);
  mavlink::SigningContext no_key{nullptr, 0, 0};
  EXPECT_EQ(mavlink::encode_frame(h, 0, payload, sizeof payload, out, sizeof out, &no_key), 0u);
  EXPECT_EQ(mavlink::encode_frame(h, 0, payload, sizeof payload, out, n - 1, &ctx), 0u);
}

}  // namespace
