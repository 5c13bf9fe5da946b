// A serial device (UART, USB-serial, pty) through termios: raw 8N1, no flow control, a chosen
// baud rate, non-blocking. Partial writes are normal (the caller keeps the rest); a hang-up
// of the peer (pty master closed, USB adapter unplugged) reads as SerialStatus::Closed.
// No heap.
#pragma once

#include <cstdint>

#include "cella/port/serial_stream.hpp"

namespace cella::port::linux_port {

enum class SerialOpenError : std::uint8_t {
  None,
  UnsupportedBaud,  ///< not one of the termios rates 1200 .. 4000000
  OpenFailed,       ///< open(2) failed (no such device, permission)
  NotATerminal,     ///< the path is not a tty
  ConfigFailed,     ///< tcsetattr failed or did not take the settings
};

class TermiosSerial final : public SerialStream {
 public:
  TermiosSerial() = default;
  ~TermiosSerial() { close(); }
  TermiosSerial(const TermiosSerial&) = delete;
  TermiosSerial& operator=(const TermiosSerial&) = delete;

  /// Opens `path` raw 8N1 at `baud`, O_NONBLOCK, CLOCAL (modem lines ignored), flushes stale
  /// input. Closes any device opened before. On error nothing is left open. A few system calls.
  SerialOpenError open(const char* path, std::uint32_t baud);
  /// Closes the device (restoring nothing: the device stays raw). O(1).
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  /// The file descriptor, for poll()/select() by the caller; -1 when closed.
  [[nodiscard]] int fd() const { return fd_; }

  /// One write(2). Never blocks. Closed after a hang-up (EIO/EPIPE), IoError otherwise.
  SerialIo write(const std::uint8_t* data, std::size_t n) override;
  /// One read(2). Never blocks. Closed once the peer hung up and nothing is left to read.
  SerialIo read(std::uint8_t* out, std::size_t capacity) override;
  /// O(1).
  SerialCounters counters() const override { return counters_; }

 private:
  int fd_ = -1;
  SerialCounters counters_{};
};

}  // namespace cella::port::linux_port
