// MAVLink 2 framing: the encoder (trailing-zero truncation like the official C library) and a
// streaming parser that resynchronises after garbage, checks CRC with CRC_EXTRA, passes over
// signed frames' signatures and unknown message ids without losing sync, and counts every kind
// of error. No heap; the parser owns a fixed 2-frame window.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink_signing.hpp"

namespace cella::drivers::mavlink {

constexpr std::uint8_t kStx = 0xFD;
constexpr std::size_t kHeaderLen = 10;
constexpr std::size_t kChecksumLen = 2;
constexpr std::size_t kSignatureLen = 13;
constexpr std::size_t kMaxPayloadLen = 255;
constexpr std::size_t kMaxFrameLen = kHeaderLen + kMaxPayloadLen + kChecksumLen + kSignatureLen;  // 280
constexpr std::uint8_t kIncompatSigned = 0x01;

/// What the CRC and the decoder need to know about one message id.
struct MessageInfo {
  std::uint32_t msgid;
  std::uint8_t crc_extra;
  std::uint8_t max_len;  ///< payload length with every extension field
};

/// The message ids this driver knows (mavlink_messages.cpp); nullptr for others. O(k), k = 9.
const MessageInfo* find_message_info(std::uint32_t msgid);

/// Header fields a sender chooses.
struct FrameHeader {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 1;
  std::uint8_t compid = 191;  ///< MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t compat_flags = 0;
};

/// One received frame. `payload` is zero-filled past `len` up to kMaxPayloadLen, so decoders
/// read truncated fields as 0 as the spec requires.
struct Frame {
  std::uint8_t len = 0;  ///< payload length on the wire (after the sender's truncation)
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::uint16_t checksum = 0;
  bool crc_checked = false;  ///< false for an unknown id: passed over by length, CRC unverifiable
  std::uint8_t payload[kMaxPayloadLen] = {};
  std::uint8_t signature[kSignatureLen] = {};  ///< copied, not verified (no keys in this driver)

  [[nodiscard]] bool is_signed() const { return (incompat_flags & kIncompatSigned) != 0; }
  /// Bytes of this frame on the wire.
  [[nodiscard]] std::size_t wire_len() const {
    return kHeaderLen + len + kChecksumLen + (is_signed() ? kSignatureLen : 0u);
  }
  /// Writes the exact wire bytes back into `out` (a .tlog record, a forwarder). Returns the
  /// length, or 0 if cap is too small. O(wire_len).
  std::size_t to_wire(std::uint8_t* out, std::size_t cap) const;
};

/// How to sign an outgoing frame (mavlink_signing.hpp). The caller keeps `timestamp` rising:
/// a receiver drops any frame not newer than the last one of the same stream.
struct SigningContext {
  const MavlinkSigningKey* key = nullptr;
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  ///< 10 us units since 2015-01-01 00:00 UTC, 48 bits
};

/// Encodes one frame: strips trailing zero payload bytes (never the first one, as the C
/// library does), computes the CRC with the message's CRC_EXTRA. With `signing`, sets the
/// signed incompat flag (which the CRC covers) and appends the 13-byte signature. Returns the
/// frame length, or 0 when msgid is unknown, full_len exceeds kMaxPayloadLen, cap is too small
/// or signing has no key. O(full_len) (+ one SHA-256 when signed), touches only `out`.
std::size_t encode_frame(const FrameHeader& header, std::uint32_t msgid, const std::uint8_t* payload,
                         std::size_t full_len, std::uint8_t* out, std::size_t cap,
                         const SigningContext* signing = nullptr);

/// Parser counters. Every byte fed ends in exactly one of frame_bytes, skipped_bytes,
/// discarded_bytes, or is still buffered: bytes_in == the three + buffered().
struct ParserCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t frame_bytes = 0;      ///< bytes of frames returned with a good CRC
  std::uint64_t skipped_bytes = 0;    ///< bytes of unknown-id frames passed over by length
  std::uint64_t discarded_bytes = 0;  ///< garbage, and the STX of every rejected candidate
  std::uint32_t frames_ok = 0;
  std::uint32_t unknown_msgid = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t bad_incompat_flags = 0;  ///< an incompat bit other than "signed"
  std::uint32_t signed_frames = 0;       ///< accepted, signature passed over
  std::uint32_t oversize_payloads = 0;   ///< accepted, longer than our definition (newer extensions)
  std::uint32_t mavlink1_stx = 0;        ///< 0xFE bytes seen outside a frame (MAVLink 1 is not spoken)
};

enum class ParseResult : std::uint8_t {
  NeedMore,      ///< no complete frame buffered; feed more bytes
  Frame,         ///< `out` holds a known frame whose CRC matched
  UnknownFrame,  ///< `out` holds a frame with an unknown id (CRC not checkable), passed over
};

class Parser {
 public:
  /// Copies up to n bytes into the window; returns how many were taken (all of them whenever
  /// next() has returned NeedMore since the last feed). O(n), never blocks.
  std::size_t feed(const std::uint8_t* data, std::size_t n);

  /// Extracts the next frame from buffered bytes. After a bad CRC or bad flags only the STX is
  /// dropped and the scan restarts one byte later, so a real frame hidden inside a false start
  /// is still found. O(window) per call worst case (window = 2 frames = 560 bytes).
  ParseResult next(Frame& out);

  /// Feeds all n bytes, calling on_frame(const Frame&, ParseResult) for each frame found.
  /// O(n * 560) worst case, O(n) for clean traffic.
  template <class OnFrame>
  void push(const std::uint8_t* data, std::size_t n, OnFrame&& on_frame) {
    while (n > 0) {
      const std::size_t taken = feed(data, n);
      data += taken;
      n -= taken;
      for (;;) {
        const ParseResult r = next(frame_);
        if (r == ParseResult::NeedMore) break;
        on_frame(static_cast<const Frame&>(frame_), r);
      }
    }
  }

  [[nodiscard]] const ParserCounters& counters() const { return counters_; }
  /// Bytes held that belong to no decision yet (a partial frame). O(1).
  [[nodiscard]] std::size_t buffered() const { return tail_ - head_; }

 private:
  void compact();
  static constexpr std::size_t kWindow = 2 * kMaxFrameLen;
  std::uint8_t buf_[kWindow] = {};
  std::size_t head_ = 0;
  std::size_t tail_ = 0;
  ParserCounters counters_;
  Frame frame_;  ///< scratch for push()
};

}  // namespace cella::drivers::mavlink
