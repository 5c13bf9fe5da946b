// A byte stream (UART, pty, TCP-like pipe), non-blocking. Implementations: termios
// (port/linux), CMSDK UART (port/cortex_m), byte pipes with fault injection (port/sim).
#pragma once

#include <cstddef>
#include <cstdint>

namespace cella::port {

enum class SerialStatus : std::uint8_t {
  Ok,       ///< `bytes` were transferred (possibly 0 when nothing was waiting / room was full)
  Closed,   ///< the peer has gone (hang-up, EOF); nothing more will flow
  IoError,  ///< any other failure of the underlying device
};

struct SerialIo {
  std::size_t bytes = 0;
  SerialStatus status = SerialStatus::Ok;
};

struct SerialCounters {
  std::uint64_t bytes_written = 0;
  std::uint64_t bytes_read = 0;
  std::uint32_t partial_writes = 0;  ///< writes that accepted fewer bytes than offered
  std::uint32_t errors = 0;
};

class SerialStream {
 public:
  /// Offers n bytes; returns how many were accepted (a partial write is normal: the caller
  /// keeps the rest). Never blocks. O(n).
  virtual SerialIo write(const std::uint8_t* data, std::size_t n) = 0;
  /// Reads up to `capacity` waiting bytes into `out`. Never blocks. O(bytes read).
  virtual SerialIo read(std::uint8_t* out, std::size_t capacity) = 0;
  /// Counters since open. O(1).
  virtual SerialCounters counters() const = 0;

 protected:
  ~SerialStream() = default;
};

}  // namespace cella::port
