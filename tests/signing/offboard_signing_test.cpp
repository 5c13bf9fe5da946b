// OffboardLink on a signed MAVLink 2 link: the simulated PX4 of the driver tests talks through
// a SigningTap that signs everything the autopilot sends (or, on purpose, does not), and
// checks everything the link sends. Spoofed, tampered and replayed frames must not move the
// link's state; genuine signed ones must. The node-mavlink cases use frames signed by an
// independent implementation (node_signer.js gen) and hand our link's output back to it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "../drivers/sim_px4.hpp"
#include "../drivers/test_doubles.hpp"
#include "alloc_guard.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/drivers/sha256.hpp"

namespace {

using namespace cella::drivers;
namespace mav = cella::drivers::mavlink;
using cella::port::Micros;

MavlinkSigningKey key_from_passphrase(const std::string& p) {  // as node-mavlink / Mission Planner
  MavlinkSigningKey k;
  Sha256 h;
  h.update(reinterpret_cast<const std::uint8_t*>(p.data()), p.size());
  h.finish(k.bytes);
  return k;
}

const MavlinkSigningKey kKey = key_from_passphrase("cella-signing-test");

/// The autopilot's side of the serial link. Frames the autopilot writes are re-encoded signed
/// with `key` (or passed on unsigned when key is null); frames the link writes are verified
/// and kept in `from_link` for the peer check.
class SigningTap final : public cella::port::SerialStream {
 public:
  explicit SigningTap(cella::port::SerialStream& inner) : inner_(inner), check_(kKey) {}

  cella::port::SerialIo write(const std::uint8_t* data, std::size_t n) override {
    if (key == nullptr) return inner_.write(data, n);
    out_parser_.push(data, n, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r != mav::ParseResult::Frame) return;
      mav::SigningContext ctx{key, 1, ++ts};
      mav::FrameHeader h;
      h.seq = f.seq, h.sysid = f.sysid, h.compid = f.compid;
      std::uint8_t buf[mav::kMaxFrameLen];
      const std::size_t len = mav::encode_frame(h, f.msgid, f.payload, f.len, buf, sizeof buf, &ctx);
      last_signed.assign(buf, buf + len);
      inner_.write(buf, len);
    });
    return {n, cella::port::SerialStatus::Ok};
  }
  cella::port::SerialIo read(std::uint8_t* out, std::size_t cap) override {
    const cella::port::SerialIo io = inner_.read(out, cap);
    from_link.insert(from_link.end(), out, out + io.bytes);
    in_parser_.push(out, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r != mav::ParseResult::Frame) return;
      std::uint8_t wire[mav::kMaxFrameLen];
      ++link_frames;
      if (check_.verify(wire, f.to_wire(wire, sizeof wire)) != SignatureCheck::Ok) ++link_frames_failing;
    });
    return io;
  }
  cella::port::SerialCounters counters() const override { return inner_.counters(); }
  /// Writes raw bytes to the link as if the autopilot had sent them (spoofs, replays).
  void inject(const std::vector<std::uint8_t>& bytes) { inner_.write(bytes.data(), bytes.size()); }

  const MavlinkSigningKey* key = &kKey;
  std::uint64_t ts = 1000;
  std::vector<std::uint8_t> last_signed;  ///< the last frame signed (to replay)
  std::vector<std::uint8_t> from_link;
  int link_frames = 0, link_frames_failing = 0;

 private:
  cella::port::SerialStream& inner_;
  mav::Parser out_parser_, in_parser_;
  MavlinkSignatureVerifier<4> check_;
};

struct SignedRig {
  cella::test::ByteChannel<> up, down;
  cella::test::SerialEnd link_end{down, up}, ap_end{up, down};
  SigningTap tap{ap_end};
  cella::test::ManualClock clock;
  std::unique_ptr<OffboardLink> link;
  std::unique_ptr<cella::test::SimPx4> ap;

  explicit SignedRig(const MavlinkSigningKey* link_key) {
    OffboardConfig cfg;
    cfg.signing_key = link_key;
    cfg.signing_link_id = 2;
    link = std::make_unique<OffboardLink>(link_end, clock, cfg);
    ap = std::make_unique<cella::test::SimPx4>(tap, cfg.profile);
  }
  void run_until(Micros end) {
    while (clock.now < end) {
      clock.now += 10000;
      ap->step(clock.now);
      cella::test::AllocationGuard guard("OffboardLink::poll (signed)");
      link->poll();
    }
  }
};

std::vector<std::uint8_t> encode_heartbeat(std::uint32_t custom_mode, std::uint8_t base_mode,
                                           const mav::SigningContext* signing) {
  mav::Heartbeat hb;
  hb.type = 2, hb.autopilot = 12, hb.system_status = 4;
  hb.custom_mode = custom_mode, hb.base_mode = base_mode;
  mav::FrameHeader h;
  h.sysid = 1, h.compid = 1;
  std::uint8_t buf[mav::kMaxFrameLen];
  const std::size_t n = mav::encode_message(h, hb, buf, sizeof buf, signing);
  return {buf, buf + n};
}

TEST(SignedOffboardLink, HandshakeCompletesAndEveryFrameSentIsSigned) {
  SignedRig rig(&kKey);
  rig.link->engage();
  rig.run_until(8000000);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_TRUE(rig.ap->armed);
  EXPECT_GT(rig.link->signing_counters().accepted, 50u);
  EXPECT_EQ(rig.link->signing_counters().bad_signature, 0u);
  EXPECT_EQ(rig.link->signing_counters().unsigned_frames, 0u);
  EXPECT_GT(rig.tap.link_frames, 100);  // heartbeats, setpoints, commands
  EXPECT_EQ(rig.tap.link_frames_failing, 0);
  EXPECT_GT(rig.ap->setpoint_times.size(), 100u);
}

TEST(SignedOffboardLink, AnUnsignedAutopilotIsNeverTrusted) {
  SignedRig rig(&kKey);
  rig.tap.key = nullptr;  // the autopilot does not sign
  rig.link->engage();
  rig.run_until(3000000);
  EXPECT_EQ(rig.link->state(), LinkState::WaitingForAutopilot);
  EXPECT_EQ(rig.link->counters().autopilot_heartbeats, 0u);
  EXPECT_EQ(rig.link->counters().poses, 0u);
  EXPECT_GT(rig.link->signing_counters().unsigned_frames, 20u);  // heartbeats + positions
  EXPECT_EQ(rig.link->signing_counters().accepted, 0u);
}

TEST(SignedOffboardLink, AnAutopilotWithAnotherKeyIsNeverTrusted) {
  SignedRig rig(&kKey);
  const MavlinkSigningKey other = key_from_passphrase("not-the-key");
  rig.tap.key = &other;
  rig.link->engage();
  rig.run_until(3000000);
  EXPECT_EQ(rig.link->state(), LinkState::WaitingForAutopilot);
  EXPECT_GT(rig.link->signing_counters().bad_signature, 20u);
  EXPECT_EQ(rig.link->signing_counters().accepted, 0u);
}

TEST(SignedOffboardLink, SpoofedAndReplayedModeChangesAreRejectedGenuineOnesAreNot) {
  SignedRig rig(&kKey);
  rig.link->engage();
  rig.run_until(8000000);
  ASSERT_EQ(rig.link->state(), LinkState::Active);
  rig.ap->silent_after = rig.clock.now;  // from here only our injected frames arrive

  // A spoofed "pilot took over" heartbeat (POSCTL, disarmed), unsigned and badly signed.
  rig.tap.inject(encode_heartbeat(0x00030000, 0x01, nullptr));
  const MavlinkSigningKey wrong = key_from_passphrase("attacker");
  mav::SigningContext forged{&wrong, 1, rig.tap.ts + 10};
  rig.tap.inject(encode_heartbeat(0x00030000, 0x01, &forged));
  // A replay of the last genuine frame (its timestamp is no longer new).
  rig.tap.inject(rig.tap.last_signed);
  rig.run_until(rig.clock.now + 100000);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_EQ(rig.link->signing_counters().unsigned_frames, 1u);
  EXPECT_EQ(rig.link->signing_counters().bad_signature, 1u);
  EXPECT_EQ(rig.link->signing_counters().replayed, 1u);
  EXPECT_EQ(rig.link->counters().mode_exits, 0u);

  // The same take-over, genuinely signed with a newer timestamp, is obeyed.
  mav::SigningContext genuine{&kKey, 1, rig.tap.ts + 20};
  rig.tap.inject(encode_heartbeat(0x00030000, 0x01, &genuine));
  rig.run_until(rig.clock.now + 100000);
  EXPECT_EQ(rig.link->state(), LinkState::Standby);
  EXPECT_EQ(rig.link->counters().mode_exits, 1u);
}

TEST(SignedOffboardLink, SpoofedCommandAcksDoNotCount) {
  SignedRig rig(&kKey);
  rig.ap->ignore_commands = true;  // the real autopilot never answers
  rig.link->engage();
  rig.run_until(1500000);
  ASSERT_EQ(rig.link->state(), LinkState::RequestingMode);
  mav::CommandAck ack;
  ack.command = mav::kCmdDoSetMode;
  ack.result = static_cast<std::uint8_t>(mav::MavResult::Denied);
  mav::FrameHeader h;
  h.sysid = 1, h.compid = 1;
  std::uint8_t buf[mav::kMaxFrameLen];
  const std::size_t n = mav::encode_message(h, ack, buf, sizeof buf);
  rig.tap.inject({buf, buf + n});
  rig.run_until(rig.clock.now + 50000);
  EXPECT_EQ(rig.link->counters().acks_rejected, 0u);
  EXPECT_EQ(rig.link->signing_counters().unsigned_frames, 1u);
  // Signed, the same denial counts.
  mav::SigningContext genuine{&kKey, 1, rig.tap.ts + 5};
  const std::size_t m = mav::encode_message(h, ack, buf, sizeof buf, &genuine);
  rig.tap.inject({buf, buf + m});
  rig.run_until(rig.clock.now + 50000);
  EXPECT_EQ(rig.link->counters().acks_rejected, 1u);
}

TEST(SignedOffboardLink, AnUnsignedLinkIsUnchanged) {
  SignedRig rig(nullptr);
  rig.tap.key = nullptr;
  rig.link->engage();
  rig.run_until(8000000);
  EXPECT_EQ(rig.link->state(), LinkState::Active);
  EXPECT_EQ(rig.tap.link_frames, rig.tap.link_frames_failing);  // nothing we sent was signed
  EXPECT_EQ(rig.link->signing_counters().accepted + rig.link->signing_counters().unsigned_frames, 0u);
}

std::vector<std::uint8_t> read_file(const char* path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Frames signed by node-mavlink (node_signer.js gen): good, good, a replay of the first, a
// tampered signature, an unsigned one, good. Only the three good ones may reach the link.
// Then our link's own signed output goes to node_signer.js check (the next ctest test).
TEST(SignedOffboardLinkPeer, FramesSignedByNodeMavlinkVerifyAndOursVerifyThere) {
  const char* in = std::getenv("CELLA_NODE_SIGNED");
  const char* out = std::getenv("CELLA_LINK_SIGNED_OUT");
  if (in == nullptr || out == nullptr) GTEST_SKIP() << "run through ctest (node-mavlink peer)";
  const std::vector<std::uint8_t> frames = read_file(in);
  ASSERT_FALSE(frames.empty());

  cella::test::ByteChannel<> up, down;
  cella::test::SerialEnd link_end{down, up}, ap_end{up, down};
  cella::test::ManualClock clock;
  OffboardConfig cfg;
  cfg.signing_key = &kKey;
  OffboardLink link(link_end, clock, cfg);
  ap_end.write(frames.data(), frames.size());
  for (int i = 0; i < 30; ++i) {
    clock.now += 50000;
    link.poll();
  }
  const SigningCounters& c = link.signing_counters();
  EXPECT_EQ(c.accepted, 3u);
  EXPECT_EQ(c.replayed, 1u);
  EXPECT_EQ(c.bad_signature, 1u);
  EXPECT_EQ(c.unsigned_frames, 1u);
  EXPECT_EQ(link.counters().autopilot_heartbeats, 3u);
  EXPECT_EQ(link.state(), LinkState::Standby);
  // Engaged, the link streams setpoints too: heartbeats and SET_POSITION_TARGET go to the peer.
  link.engage();
  SetpointEnu sp;
  sp.value = cella::Vec3(1.0f, 2.0f, 3.0f);
  for (int i = 0; i < 10; ++i) {
    clock.now += 50000;
    ASSERT_EQ(link.set_setpoint(sp), SetpointError::None);
    link.poll();
  }
  EXPECT_EQ(link.state(), LinkState::PreStreaming);
  EXPECT_GE(link.counters().setpoints_sent, 9u);
  // Our stamps must be above node-mavlink's (newest accepted + 1 at least).
  std::vector<std::uint8_t> sent(up.size());
  up.read(sent.data(), sent.size());
  ASSERT_GT(sent.size(), 0u);
  std::ofstream(out, std::ios::binary)
      .write(reinterpret_cast<const char*>(sent.data()), static_cast<std::streamsize>(sent.size()));
}

}  // namespace
