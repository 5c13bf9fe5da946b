#include "cella/drivers/capture.hpp"

#include <cstring>

namespace cella::drivers {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";

// Writes v as exactly `digits` decimal digits (zero-padded) at out; returns digits.
std::size_t put_decimal(char* out, std::uint64_t v, std::size_t digits) {
  for (std::size_t i = digits; i-- > 0;) {
    out[i] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  }
  return digits;
}
std::size_t decimal_digits(std::uint64_t v) {
  std::size_t d = 1;
  while (v >= 10u) v /= 10u, ++d;
  return d;
}
}  // namespace

std::size_t format_tlog_record(port::Micros t_us, const std::uint8_t* frame, std::size_t n, std::uint8_t* out,
                               std::size_t cap) {
  if (cap < n + 8) return 0;
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(t_us >> (56 - 8 * i));
  std::memcpy(out + 8, frame, n);
  return n + 8;
}

std::size_t format_candump_line(port::Micros t_us, const char* ifname, const port::CanFrame& frame, char* out,
                                std::size_t cap) {
  if (!frame.valid() || ifname == nullptr) return 0;
  const std::size_t name_len = std::strlen(ifname);
  const std::uint64_t sec = t_us / 1000000u, usec = t_us % 1000000u;
  const std::size_t sec_digits = decimal_digits(sec) < 10 ? 10 : decimal_digits(sec);  // candump: %010lu
  const std::size_t id_digits = frame.extended ? 8 : 3;
  const std::size_t need = 1 + sec_digits + 1 + 6 + 2 + name_len + 1 + id_digits + 1 + 2u * frame.dlc + 1;
  if (name_len == 0 || name_len > 15 || need > cap) return 0;
  std::size_t k = 0;
  out[k++] = '(';
  k += put_decimal(out + k, sec, sec_digits);
  out[k++] = '.';
  k += put_decimal(out + k, usec, 6);
  out[k++] = ')';
  out[k++] = ' ';
  std::memcpy(out + k, ifname, name_len);
  k += name_len;
  out[k++] = ' ';
  for (std::size_t i = id_digits; i-- > 0;) out[k++] = kHex[(frame.id >> (4u * i)) & 0xFu];
  out[k++] = '#';
  for (std::size_t i = 0; i < frame.dlc; ++i) {
    out[k++] = kHex[frame.data[i] >> 4];
    out[k++] = kHex[frame.data[i] & 0xFu];
  }
  out[k++] = '\n';
  return k;
}

void TlogRecorder::on_bytes(port::Micros t, port::Direction dir, const std::uint8_t* data, std::size_t n) {
  mavlink::Parser& parser = dir == port::Direction::Tx ? tx_ : rx_;
  parser.push(data, n, [&](const mavlink::Frame& f, mavlink::ParseResult) {
    std::uint8_t wire[mavlink::kMaxFrameLen];
    std::uint8_t record[kTlogRecordMax];
    const std::size_t w = f.to_wire(wire, sizeof wire);
    const std::size_t r = format_tlog_record(t, wire, w, record, sizeof record);
    if (w == 0 || r == 0) {
      ++counters_.oversize;
      return;
    }
    sink_.write_record(record, r);
    ++counters_.records;
  });
}

void CandumpRecorder::on_can_frame(port::Micros t, port::Direction, const port::CanFrame& frame) {
  char line[kCandumpLineMax];
  const std::size_t n = format_candump_line(t, ifname_, frame, line, sizeof line);
  if (n == 0) {
    ++counters_.oversize;
    return;
  }
  sink_.write_record(reinterpret_cast<const std::uint8_t*>(line), n);
  ++counters_.records;
}

}  // namespace cella::drivers
