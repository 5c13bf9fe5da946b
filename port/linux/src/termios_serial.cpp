#include "cella/port/linux/termios_serial.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>

namespace cella::port::linux_port {
namespace {

bool baud_constant(std::uint32_t baud, speed_t* out) {
  struct Rate {
    std::uint32_t baud;
    speed_t constant;
  };
  static constexpr Rate kRates[] = {
      {1200u, B1200},       {2400u, B2400},       {4800u, B4800},       {9600u, B9600},
      {19200u, B19200},     {38400u, B38400},     {57600u, B57600},     {115200u, B115200},
      {230400u, B230400},   {460800u, B460800},   {500000u, B500000},   {576000u, B576000},
      {921600u, B921600},   {1000000u, B1000000}, {1500000u, B1500000}, {2000000u, B2000000},
      {3000000u, B3000000}, {4000000u, B4000000},
  };
  for (const Rate& r : kRates) {
    if (r.baud == baud) {
      *out = r.constant;
      return true;
    }
  }
  return false;
}

}  // namespace

SerialOpenError TermiosSerial::open(const char* path, std::uint32_t baud) {
  close();
  speed_t speed = B0;
  if (!baud_constant(baud, &speed)) return SerialOpenError::UnsupportedBaud;
  const int fd = ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return SerialOpenError::OpenFailed;
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    ::close(fd);
    return SerialOpenError::NotATerminal;
  }
  cfmakeraw(&tio);  // no echo, no line editing, no CR/LF mapping, no signals, 8 data bits, no parity
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB | CSIZE);
  tio.c_cflag |= CS8 | CREAD | CLOCAL;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN 1 with O_NONBLOCK: an empty read fails with EAGAIN, so a read of 0 means hang-up.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  termios check{};
  if (tcsetattr(fd, TCSANOW, &tio) != 0 || tcgetattr(fd, &check) != 0 || cfgetospeed(&check) != speed ||
      (check.c_cflag & CSIZE) != CS8 || (check.c_cflag & (PARENB | CSTOPB)) != 0u) {
    ::close(fd);
    return SerialOpenError::ConfigFailed;
  }
  tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  counters_ = SerialCounters{};
  return SerialOpenError::None;
}

void TermiosSerial::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

SerialIo TermiosSerial::write(const std::uint8_t* data, std::size_t n) {
  SerialIo io;
  if (fd_ < 0) {
    io.status = SerialStatus::Closed;
    return io;
  }
  if (n == 0u) return io;
  const ssize_t r = ::write(fd_, data, n);
  if (r < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
      ++counters_.partial_writes;  // nothing accepted: the output buffer is full
      return io;
    }
    io.status = (errno == EIO || errno == EPIPE) ? SerialStatus::Closed : SerialStatus::IoError;
    ++counters_.errors;
    return io;
  }
  io.bytes = static_cast<std::size_t>(r);
  counters_.bytes_written += io.bytes;
  if (io.bytes < n) ++counters_.partial_writes;
  return io;
}

SerialIo TermiosSerial::read(std::uint8_t* out, std::size_t capacity) {
  SerialIo io;
  if (fd_ < 0) {
    io.status = SerialStatus::Closed;
    return io;
  }
  if (capacity == 0u) return io;
  const ssize_t r = ::read(fd_, out, capacity);
  if (r > 0) {
    io.bytes = static_cast<std::size_t>(r);
    counters_.bytes_read += io.bytes;
    return io;
  }
  if (r == 0) {  // VMIN 1: end of file, the line was hung up
    io.status = SerialStatus::Closed;
    return io;
  }
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return io;
  // A pty whose master has gone reads EIO; so does a vanished USB adapter.
  io.status = errno == EIO ? SerialStatus::Closed : SerialStatus::IoError;
  ++counters_.errors;
  return io;
}

}  // namespace cella::port::linux_port
