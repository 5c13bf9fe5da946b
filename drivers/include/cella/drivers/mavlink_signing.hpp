// MAVLink 2 message signing (the specification's "Message Signing"): a 13-byte trailer of
// link id (1), timestamp (6, little-endian, 10 us units since 2015-01-01 00:00 UTC) and the
// first 6 bytes of SHA-256(secret key | header | payload | CRC | link id | timestamp).
// The header includes the 0xFD magic and an incompat_flags byte with bit 0 (signed) already
// set, since the CRC covers it. No heap; stream table capacity is a template parameter.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cella::drivers {

struct MavlinkSigningKey {
  std::uint8_t bytes[32] = {};
};

struct MavlinkSignature {
  static constexpr std::size_t kTrailerBytes = 13;
  static constexpr std::uint8_t kIncompatSigned = 0x01;
  /// 1 minute in signature time units: how far behind the local clock a new stream may start.
  static constexpr std::uint64_t kMaxAgeUnits = 6000000;
  static constexpr std::uint64_t kTimestampMask = 0xFFFFFFFFFFFFull;
};

/// Writes the 13-byte trailer for `frame[0..frame_len)` (magic through CRC, flag already
/// set) into `trailer`. O(frame_len) (one SHA-256 over at most 324 bytes).
void mavlink_sign(const MavlinkSigningKey& key, const std::uint8_t* frame, std::size_t frame_len,
                  std::uint8_t link_id, std::uint64_t timestamp,
                  std::uint8_t trailer[MavlinkSignature::kTrailerBytes]);

enum class SignatureCheck : std::uint8_t {
  Ok,
  Unsigned,      ///< the signed flag is clear
  Malformed,     ///< too short to hold a header, payload, CRC and trailer
  BadSignature,  ///< the 6 signature bytes do not match the key
  Replayed,      ///< timestamp not newer than the last one seen on this stream
  TooOld,        ///< a new stream more than a minute behind the local timestamp
  TableFull,     ///< a new stream, but every slot of the stream table is in use
};

struct SigningCounters {
  std::uint32_t accepted = 0;
  std::uint32_t unsigned_frames = 0;
  std::uint32_t malformed = 0;
  std::uint32_t bad_signature = 0;
  std::uint32_t replayed = 0;
  std::uint32_t too_old = 0;
  std::uint32_t table_full = 0;
};

/// Verifies incoming signed frames and rejects replays, per (link id, system id, component
/// id) stream, as the specification asks. verify() is O(frame) + O(MaxStreams).
template <std::size_t MaxStreams>
class MavlinkSignatureVerifier {
  static_assert(MaxStreams > 0, "need at least one stream slot");

 public:
  explicit MavlinkSignatureVerifier(const MavlinkSigningKey& key) : key_(key) {}

  /// Checks `frame[0..len)`, a whole frame including its 13-byte trailer. Only an Ok frame
  /// updates the stream table and the local timestamp; any other answer changes nothing but
  /// the counters.
  SignatureCheck verify(const std::uint8_t* frame, std::size_t len) {
    const SignatureCheck r = check(frame, len);
    count(r);
    return r;
  }

  /// The newest timestamp accepted (or set); outgoing frames must be stamped above it.
  [[nodiscard]] std::uint64_t local_timestamp() const { return local_ts_; }
  /// Sets the local clock in signature units (e.g. from GPS time). Never moves it backwards. O(1).
  void set_local_timestamp(std::uint64_t ts) {
    if (ts > local_ts_) local_ts_ = ts & MavlinkSignature::kTimestampMask;
  }
  [[nodiscard]] const SigningCounters& counters() const { return counters_; }

 private:
  struct Stream {
    bool used = false;
    std::uint8_t link_id = 0, sysid = 0, compid = 0;
    std::uint64_t last_ts = 0;
  };

  SignatureCheck check(const std::uint8_t* frame, std::size_t len) {
    if (frame == nullptr || len < 12u || frame[0] != 0xFDu) return SignatureCheck::Malformed;
    if ((frame[2] & MavlinkSignature::kIncompatSigned) == 0u) return SignatureCheck::Unsigned;
    const std::size_t body = 10u + frame[1] + 2u;
    if (len != body + MavlinkSignature::kTrailerBytes) return SignatureCheck::Malformed;
    const std::uint8_t* t = frame + body;
    std::uint64_t ts = 0;
    for (int i = 5; i >= 0; --i) ts = (ts << 8) | t[1 + i];
    std::uint8_t want[MavlinkSignature::kTrailerBytes];
    mavlink_sign(key_, frame, body, t[0], ts, want);
    std::uint8_t diff = 0;  // constant time over the 6 signature bytes
    for (std::size_t i = 7; i < MavlinkSignature::kTrailerBytes; ++i)
      diff = static_cast<std::uint8_t>(diff | (want[i] ^ t[i]));
    if (diff != 0u) return SignatureCheck::BadSignature;

    const std::uint8_t link = t[0], sysid = frame[5], compid = frame[6];
    Stream* free_slot = nullptr;
    for (Stream& s : streams_) {
      if (s.used && s.link_id == link && s.sysid == sysid && s.compid == compid) {
        if (ts <= s.last_ts) return SignatureCheck::Replayed;
        s.last_ts = ts;
        set_local_timestamp(ts);
        return SignatureCheck::Ok;
      }
      if (!s.used && free_slot == nullptr) free_slot = &s;
    }
    if (ts + MavlinkSignature::kMaxAgeUnits < local_ts_) return SignatureCheck::TooOld;
    if (free_slot == nullptr) return SignatureCheck::TableFull;
    free_slot->used = true;
    free_slot->link_id = link;
    free_slot->sysid = sysid;
    free_slot->compid = compid;
    free_slot->last_ts = ts;
    set_local_timestamp(ts);
    return SignatureCheck::Ok;
  }

  void count(SignatureCheck r) {
    // One counter per answer, in SignatureCheck's order.
    static constexpr std::uint32_t SigningCounters::*kCounterOf[] = {
        &SigningCounters::accepted,      &SigningCounters::unsigned_frames, &SigningCounters::malformed,
        &SigningCounters::bad_signature, &SigningCounters::replayed,        &SigningCounters::too_old,
        &SigningCounters::table_full,
    };
    static_assert(
        sizeof kCounterOf / sizeof kCounterOf[0] == static_cast<std::size_t>(SignatureCheck::TableFull) + 1u,
        "one counter per SignatureCheck");
    ++(counters_.*kCounterOf[static_cast<std::size_t>(r)]);
  }

  MavlinkSigningKey key_;
  Stream streams_[MaxStreams];
  std::uint64_t local_ts_ = 0;
  SigningCounters counters_;
};

}  // namespace cella::drivers
