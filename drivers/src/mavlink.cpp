#include "cella/drivers/mavlink.hpp"

#include <cstring>

#include "cella/drivers/byte_order.hpp"
#include "cella/drivers/crc16.hpp"

namespace cella::drivers::mavlink {

std::size_t Frame::to_wire(std::uint8_t* out, std::size_t cap) const {
  const std::size_t n = wire_len();
  if (cap < n) return 0;
  out[0] = kStx;
  out[1] = len;
  out[2] = incompat_flags;
  out[3] = compat_flags;
  out[4] = seq;
  out[5] = sysid;
  out[6] = compid;
  out[7] = static_cast<std::uint8_t>(msgid);
  out[8] = static_cast<std::uint8_t>(msgid >> 8);
  out[9] = static_cast<std::uint8_t>(msgid >> 16);
  std::memcpy(out + kHeaderLen, payload, len);
  put_u16_le(out + kHeaderLen + len, checksum);
  if (is_signed()) std::memcpy(out + kHeaderLen + len + kChecksumLen, signature, kSignatureLen);
  return n;
}

std::size_t encode_frame(const FrameHeader& header, std::uint32_t msgid, const std::uint8_t* payload,
                         std::size_t full_len, std::uint8_t* out, std::size_t cap,
                         const SigningContext* signing) {
  const MessageInfo* info = find_message_info(msgid);
  if (info == nullptr || full_len > kMaxPayloadLen) return 0;
  if (signing != nullptr && signing->key == nullptr) return 0;
  std::size_t len = full_len;
  while (len > 1 && payload[len - 1] == 0) --len;  // the C library keeps at least one byte
  const std::size_t n = kHeaderLen + len + kChecksumLen;
  if (cap < n + (signing != nullptr ? kSignatureLen : 0u)) return 0;
  out[0] = kStx;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = signing != nullptr ? kIncompatSigned : 0u;
  out[3] = header.compat_flags;
  out[4] = header.seq;
  out[5] = header.sysid;
  out[6] = header.compid;
  out[7] = static_cast<std::uint8_t>(msgid);
  out[8] = static_cast<std::uint8_t>(msgid >> 8);
  out[9] = static_cast<std::uint8_t>(msgid >> 16);
  if (len > 0) std::memcpy(out + kHeaderLen, payload, len);
  std::uint16_t crc = crc16_mcrf4xx(out + 1, kHeaderLen - 1 + len);
  crc = crc16_mcrf4xx_step(crc, info->crc_extra);
  put_u16_le(out + kHeaderLen + len, crc);
  if (signing == nullptr) return n;
  mavlink_sign(*signing->key, out, n, signing->link_id, signing->timestamp, out + n);
  return n + kSignatureLen;
}

void Parser::compact() {
  if (head_ == 0) return;
  const std::size_t n = tail_ - head_;
  if (n > 0) std::memmove(buf_, buf_ + head_, n);
  head_ = 0;
  tail_ = n;
}

std::size_t Parser::feed(const std::uint8_t* data, std::size_t n) {
  if (kWindow - tail_ < n) compact();
  const std::size_t room = kWindow - tail_;
  const std::size_t take = n < room ? n : room;
  std::memcpy(buf_ + tail_, data, take);
  tail_ += take;
  counters_.bytes_in += take;
  return take;
}

ParseResult Parser::next(Frame& out) {
  for (;;) {
    std::size_t i = head_;
    while (i < tail_ && buf_[i] != kStx) {
      if (buf_[i] == 0xFE) ++counters_.mavlink1_stx;
      ++i;
    }
    counters_.discarded_bytes += i - head_;
    head_ = i;
    const std::size_t avail = tail_ - head_;
    if (avail < kHeaderLen) {
      compact();
      return ParseResult::NeedMore;
    }
    const std::uint8_t* p = buf_ + head_;
    const std::uint8_t len = p[1];
    const std::uint8_t incompat = p[2];
    if ((incompat & static_cast<std::uint8_t>(~kIncompatSigned)) != 0) {
      ++counters_.bad_incompat_flags;
      ++counters_.discarded_bytes;
      ++head_;
      continue;
    }
    const bool is_signed = (incompat & kIncompatSigned) != 0;
    const std::size_t total = kHeaderLen + len + kChecksumLen + (is_signed ? kSignatureLen : 0u);
    if (avail < total) {
      compact();
      return ParseResult::NeedMore;
    }
    const std::uint32_t msgid =
        std::uint32_t{p[7]} | (std::uint32_t{p[8]} << 8) | (std::uint32_t{p[9]} << 16);
    const std::uint16_t checksum = get_u16_le(p + kHeaderLen + len);
    const MessageInfo* info = find_message_info(msgid);
    if (info != nullptr) {
      std::uint16_t crc = crc16_mcrf4xx(p + 1, kHeaderLen - 1 + len);
      crc = crc16_mcrf4xx_step(crc, info->crc_extra);
      if (crc != checksum) {
        ++counters_.crc_errors;
        ++counters_.discarded_bytes;
        ++head_;
        continue;
      }
    }
    out.len = len;
    out.incompat_flags = incompat;
    out.compat_flags = p[3];
    out.seq = p[4];
    out.sysid = p[5];
    out.compid = p[6];
    out.msgid = msgid;
    out.checksum = checksum;
    out.crc_checked = info != nullptr;
    std::memcpy(out.payload, p + kHeaderLen, len);
    std::memset(out.payload + len, 0, kMaxPayloadLen - len);
    if (is_signed) {
      std::memcpy(out.signature, p + kHeaderLen + len + kChecksumLen, kSignatureLen);
    } else {
      std::memset(out.signature, 0, kSignatureLen);
    }
    head_ += total;
    if (info == nullptr) {
      ++counters_.unknown_msgid;
      counters_.skipped_bytes += total;
      return ParseResult::UnknownFrame;
    }
    ++counters_.frames_ok;
    counters_.frame_bytes += total;
    if (is_signed) ++counters_.signed_frames;
    if (len > info->max_len) ++counters_.oversize_payloads;
    return ParseResult::Frame;
  }
}

}  // namespace cella::drivers::mavlink
