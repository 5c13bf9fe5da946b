// Capture formats for users' tools, into caller buffers (file writing is host code):
//   .tlog        what QGroundControl and MAVExplorer read: per frame an 8-byte big-endian
//                microsecond timestamp, then the MAVLink frame as on the wire
//   candump -L   what can-utils' canplayer / log2asc and SavvyCAN read:
//                "(1700000000.000100) can0 1004060A#0002A8AFF7C020C0"
// The recorders are the sinks of the port taps (port/capture_tap.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink.hpp"
#include "cella/port/can_bus.hpp"
#include "cella/port/capture_tap.hpp"

namespace cella::drivers {

constexpr std::size_t kTlogRecordMax = 8 + mavlink::kMaxFrameLen;
/// "(" 20.6 ") " ifname " " 8 "#" 16 "\n" with a 15-character interface name.
constexpr std::size_t kCandumpLineMax = 80;

/// One .tlog record. Returns its length (8 + n), 0 if cap is too small. O(n).
std::size_t format_tlog_record(port::Micros t_us, const std::uint8_t* frame, std::size_t n, std::uint8_t* out,
                               std::size_t cap);

/// One candump -L line with its '\n'; not NUL-terminated. Extended ids print as 8 hex digits,
/// standard ids as 3, data as uppercase hex. Returns the length, 0 if cap is too small, the
/// frame invalid or ifname longer than 15 characters. O(dlc).
std::size_t format_candump_line(port::Micros t_us, const char* ifname, const port::CanFrame& frame, char* out,
                                std::size_t cap);

/// Where finished records go (a file on the host, a flash log on an MCU).
class RecordSink {
 public:
  virtual void write_record(const std::uint8_t* data, std::size_t n) = 0;

 protected:
  ~RecordSink() = default;
};

struct CaptureCounters {
  std::uint32_t records = 0;
  std::uint32_t oversize = 0;  ///< could not be formatted (never for valid input)
};

/// Splits each direction's byte stream into MAVLink frames (known ids and unknown ones
/// alike) and writes one .tlog record per frame, stamped when its last byte passed the tap.
/// O(n) per on_bytes call plus the parser's resynchronisation; bad-CRC bytes are not logged.
class TlogRecorder final : public port::ByteSink {
 public:
  explicit TlogRecorder(RecordSink& sink) : sink_(sink) {}
  void on_bytes(port::Micros t, port::Direction dir, const std::uint8_t* data, std::size_t n) override;
  [[nodiscard]] const CaptureCounters& counters() const { return counters_; }

 private:
  RecordSink& sink_;
  mavlink::Parser tx_, rx_;
  CaptureCounters counters_;
};

/// One candump -L line per frame, both directions, on interface `ifname` (kept by pointer).
class CandumpRecorder final : public port::CanFrameSink {
 public:
  CandumpRecorder(RecordSink& sink, const char* ifname) : sink_(sink), ifname_(ifname) {}
  void on_can_frame(port::Micros t, port::Direction dir, const port::CanFrame& frame) override;
  [[nodiscard]] const CaptureCounters& counters() const { return counters_; }

 private:
  RecordSink& sink_;
  const char* ifname_;
  CaptureCounters counters_;
};

}  // namespace cella::drivers
