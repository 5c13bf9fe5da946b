// Fuzzes DroneCAN reassembly: an arbitrary stream of frames (id, dlc, data, time step) from a
// few sources into a bounded receiver. Never a crash; a completed transfer never exceeds its
// type's maximum and decodes safely; counters stay consistent. Then a payload taken from the
// input is split by encode_transfer and must reassemble to exactly itself.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cella/drivers/dronecan.hpp"

namespace dc = cella::drivers::dronecan;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dc::DataTypeEntry types[] = {
      {dc::TransferKind::Message, dc::EscStatus::kId, dc::EscStatus::kSignature, dc::EscStatus::kMaxPayload},
      {dc::TransferKind::Message, dc::RawCommand::kId, dc::RawCommand::kSignature,
       dc::RawCommand::kMaxPayload},
      {dc::TransferKind::Message, dc::ArrayCommand::kId, dc::ArrayCommand::kSignature,
       dc::ArrayCommand::kMaxPayload},
      {dc::TransferKind::Request, dc::kParamGetSetId, dc::kParamGetSetSignature, 100},
  };
  dc::TransferReceiver<64, 3> rx(types, 4, 10);
  dc::Transfer<64> t;
  cella::port::Micros now = 0;
  std::uint32_t complete = 0, frames = 0;
  std::size_t off = 0;
  for (; off + 11 <= size && off < 11 * 4000; off += 11) {
    const std::uint8_t* p = data + off;
    cella::port::CanFrame f;
    f.extended = true;
    static const std::uint16_t ids[] = {dc::EscStatus::kId, dc::RawCommand::kId, dc::ArrayCommand::kId, 341};
    if (p[0] & 0x80u) {  // a service frame, sometimes for us
      f.id = (24u << 24) | (11u << 16) | ((p[0] & 1u) << 15) | ((p[0] & 2u ? 10u : 11u) << 8) | 0x80u |
             (1u + (p[1] & 3u));
    } else {
      f.id = (static_cast<std::uint32_t>(p[0] & 0x1Fu) << 24) |
             (static_cast<std::uint32_t>(ids[p[1] & 3u]) << 8) | ((p[1] >> 2) & 0x7Fu);
    }
    f.dlc = static_cast<std::uint8_t>(p[2] % 9u);
    std::memcpy(f.data, p + 3, 8);
    now += static_cast<cella::port::Micros>(p[1] >> 4) * 200000u;  // sometimes long gaps: session timeouts
    ++frames;
    if (rx.accept(f, now, t) == dc::Accept::Complete) {
      ++complete;
      std::uint16_t max = 0;
      for (const auto& e : types) {
        if (e.kind == t.meta.kind && e.data_type_id == t.meta.data_type_id) max = e.max_payload;
      }
      if (t.len > max) std::abort();
      dc::EscStatus es;
      dc::RawCommand raw;
      dc::ArrayCommand arr;
      (void)dc::EscStatus::decode(t.payload, t.len, es);
      (void)dc::RawCommand::decode(t.payload, t.len, raw);
      (void)dc::ArrayCommand::decode(t.payload, t.len, arr);
    }
  }
  if (rx.counters().frames != frames || rx.counters().transfers != complete) std::abort();

  // Round trip: the rest of the input as a RawCommand-sized payload.
  const std::size_t n = (size - off) % (dc::RawCommand::kMaxPayload + 1);
  dc::TransferMeta meta;
  meta.data_type_id = dc::RawCommand::kId;
  meta.source_node_id = 42;
  meta.transfer_id = static_cast<std::uint8_t>(n & 31u);
  cella::port::CanFrame out[8];
  const std::size_t k = dc::encode_transfer(meta, dc::RawCommand::kSignature, data + off, n, out, 8);
  if (k != dc::frames_for(n)) std::abort();
  dc::TransferReceiver<64, 1> rx2(types, 4, 10);
  for (std::size_t i = 0; i < k; ++i) {
    const dc::Accept a = rx2.accept(out[i], 0, t);
    if (a != (i + 1 == k ? dc::Accept::Complete : dc::Accept::Incomplete)) std::abort();
  }
  if (t.len != n || (n > 0 && std::memcmp(t.payload, data + off, n) != 0)) std::abort();
  return 0;
}
