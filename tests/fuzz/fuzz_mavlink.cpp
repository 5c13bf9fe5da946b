// Fuzzes the MAVLink 2 parser with arbitrary byte streams in arbitrary chunks: it must never
// crash, every frame it accepts must carry a CRC that an independent bitwise CRC confirms,
// decoding any accepted frame must be safe, and the byte counters must add up.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "cella/drivers/mavlink_messages.hpp"

namespace mav = cella::drivers::mavlink;

namespace {
bool crc_confirmed(const mav::Frame& f) {
  std::uint8_t wire[mav::kMaxFrameLen];
  if (f.to_wire(wire, sizeof wire) != f.wire_len()) return false;
  const mav::MessageInfo* info = mav::find_message_info(f.msgid);
  if (info == nullptr) return false;
  std::uint16_t crc = 0xFFFF;
  auto acc = [&](std::uint8_t b) {
    crc = static_cast<std::uint16_t>(crc ^ b);
    for (int i = 0; i < 8; ++i) {
      crc = (crc & 1u) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408u)
                       : static_cast<std::uint16_t>(crc >> 1);
    }
  };
  for (std::size_t i = 1; i < mav::kHeaderLen + f.len; ++i) acc(wire[i]);
  acc(info->crc_extra);
  return crc == f.checksum;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static mav::Parser storage;  // ~1 KiB: keep it off the fuzzer's stack, reset per input
  storage = mav::Parser{};
  mav::Parser* parser = &storage;
  if (size == 0) return 0;
  const std::size_t chunk = 1u + data[0];  // the first byte picks the read size
  ++data, --size;
  std::size_t frames = 0;
  for (std::size_t off = 0; off < size; off += chunk) {
    const std::size_t n = size - off < chunk ? size - off : chunk;
    parser->push(data + off, n, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r == mav::ParseResult::Frame) {
        ++frames;
        if (!crc_confirmed(f)) std::abort();
        mav::Heartbeat hb;
        mav::CommandAck ack;
        mav::Odometry od;
        mav::ObstacleDistance obs;
        mav::SetPositionTargetLocalNed sp;
        (void)mav::decode_message(f, hb);
        (void)mav::decode_message(f, ack);
        (void)mav::decode_message(f, od);
        (void)mav::decode_message(f, obs);
        (void)mav::decode_message(f, sp);
      } else if (f.crc_checked) {
        std::abort();  // an unknown id can never claim a checked CRC
      }
    });
  }
  const mav::ParserCounters& c = parser->counters();
  if (c.bytes_in != size) std::abort();
  if (c.bytes_in != c.frame_bytes + c.skipped_bytes + c.discarded_bytes + parser->buffered()) std::abort();
  if (c.frames_ok != frames) std::abort();
  return 0;
}
