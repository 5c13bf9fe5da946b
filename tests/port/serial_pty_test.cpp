// TermiosSerial on a real pseudo-terminal pair (openpty): the device under test opens the
// slave by name, the test drives the master as the peer. Bytes must round-trip unchanged
// (raw mode: no CR/LF mapping, no XON/XOFF, no signals) at the configured settings; a full
// output buffer gives counted partial writes and loses nothing; a closed peer is detected.
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

#include "alloc_guard.hpp"
#include "cella/port/linux/termios_serial.hpp"

namespace {

using cella::port::SerialStatus;
using cella::port::linux_port::SerialOpenError;
using cella::port::linux_port::TermiosSerial;

class PtyPair : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(openpty(&master_, &slave_, name_, nullptr, nullptr), 0) << std::strerror(errno);
    // The device under test opens the slave by its path, as it would /dev/ttyUSB0.
    ::close(slave_);
    slave_ = -1;
  }
  void TearDown() override {
    if (master_ >= 0) ::close(master_);
  }
  // Reads from the master until `n` bytes arrived (the pty is local: a few polls suffice).
  std::size_t read_master(std::uint8_t* out, std::size_t n) {
    std::size_t got = 0;
    for (int spins = 0; got < n && spins < 2000; ++spins) {
      const ssize_t r = ::read(master_, out + got, n - got);
      if (r > 0)
        got += static_cast<std::size_t>(r);
      else
        usleep(100);
    }
    return got;
  }
  int master_ = -1;
  int slave_ = -1;
  char name_[128] = {};
};

TEST_F(PtyPair, OpensRaw8N1AtTheConfiguredBaud) {
  TermiosSerial port;
  ASSERT_EQ(port.open(name_, 57600u), SerialOpenError::None);
  termios tio{};
  ASSERT_EQ(tcgetattr(port.fd(), &tio), 0);
  EXPECT_EQ(cfgetospeed(&tio), static_cast<speed_t>(B57600));
  EXPECT_EQ(cfgetispeed(&tio), static_cast<speed_t>(B57600));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_NE(tio.c_cflag & CLOCAL, 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
  EXPECT_EQ(tio.c_iflag & (IXON | IXOFF | ICRNL | INLCR | ISTRIP), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
}

TEST_F(PtyPair, RejectsUnsupportedBaudAndMissingDevices) {
  TermiosSerial port;
  EXPECT_EQ(port.open(name_, 12345u), SerialOpenError::UnsupportedBaud);
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(port.open("/dev/does-not-exist-cella", 115200u), SerialOpenError::OpenFailed);
  EXPECT_EQ(port.open("/dev/null", 115200u), SerialOpenError::NotATerminal);
  EXPECT_FALSE(port.is_open());
}

TEST_F(PtyPair, EveryByteValueRoundTripsBothWays) {
  TermiosSerial port;
  ASSERT_EQ(port.open(name_, 115200u), SerialOpenError::None);
  std::uint8_t all[256];
  for (int i = 0; i < 256; ++i) all[i] = static_cast<std::uint8_t>(i);

  // Device -> peer.
  {
    cella::test::AllocationGuard guard("termios write");
    const auto io = port.write(all, sizeof all);
    ASSERT_EQ(io.status, SerialStatus::Ok);
    ASSERT_EQ(io.bytes, sizeof all);
  }
  std::uint8_t got[256] = {};
  ASSERT_EQ(read_master(got, sizeof got), sizeof got);
  EXPECT_EQ(std::memcmp(got, all, sizeof all), 0);

  // Peer -> device, read in small pieces.
  ASSERT_EQ(::write(master_, all, sizeof all), static_cast<ssize_t>(sizeof all));
  std::uint8_t back[256] = {};
  std::size_t n = 0;
  for (int spins = 0; n < sizeof back && spins < 2000; ++spins) {
    cella::test::AllocationGuard guard("termios read");
    const auto io = port.read(back + n, std::min<std::size_t>(17, sizeof back - n));
    ASSERT_EQ(io.status, SerialStatus::Ok);
    n += io.bytes;
    if (io.bytes == 0) usleep(100);
  }
  ASSERT_EQ(n, sizeof back);
  EXPECT_EQ(std::memcmp(back, all, sizeof all), 0);
  EXPECT_EQ(port.counters().bytes_written, 256u);
  EXPECT_EQ(port.counters().bytes_read, 256u);
  // Nothing waiting: a non-blocking read returns at once with 0 bytes, still Ok.
  const auto idle = port.read(back, sizeof back);
  EXPECT_EQ(idle.status, SerialStatus::Ok);
  EXPECT_EQ(idle.bytes, 0u);
}

TEST_F(PtyPair, FullBufferGivesPartialWritesAndLosesNothing) {
  TermiosSerial port;
  ASSERT_EQ(port.open(name_, 115200u), SerialOpenError::None);
  static std::uint8_t pattern[1 << 20];
  for (std::size_t i = 0; i < sizeof pattern; ++i) pattern[i] = static_cast<std::uint8_t>(i * 7u + i / 251u);
  // The peer does not read: the pty buffer fills and writes come back short.
  std::size_t accepted = 0;
  int short_writes = 0;
  while (accepted < sizeof pattern && short_writes < 3) {
    const auto io = port.write(pattern + accepted, std::min<std::size_t>(4096, sizeof pattern - accepted));
    ASSERT_EQ(io.status, SerialStatus::Ok);
    accepted += io.bytes;
    if (io.bytes < 4096) ++short_writes;
  }
  ASSERT_LT(accepted, sizeof pattern) << "the pty never filled up";
  EXPECT_GE(port.counters().partial_writes, 3u);
  EXPECT_EQ(port.counters().bytes_written, accepted);
  // The peer drains: exactly the accepted bytes, in order, then the rest goes through too.
  static std::uint8_t got[1 << 20];
  std::size_t n = 0;
  std::size_t sent = accepted;
  for (int spins = 0; n < sizeof pattern && spins < 200000; ++spins) {
    const ssize_t r = ::read(master_, got + n, sizeof got - n);
    if (r > 0) n += static_cast<std::size_t>(r);
    if (sent < sizeof pattern) sent += port.write(pattern + sent, sizeof pattern - sent).bytes;
    if (r <= 0) usleep(50);
  }
  ASSERT_EQ(n, sizeof pattern);
  EXPECT_EQ(std::memcmp(got, pattern, sizeof pattern), 0);
}

TEST_F(PtyPair, ClosedPeerIsDetectedOnReadAndWrite) {
  TermiosSerial port;
  ASSERT_EQ(port.open(name_, 115200u), SerialOpenError::None);
  ::close(master_);
  master_ = -1;
  std::uint8_t buf[8];
  auto io = port.read(buf, sizeof buf);
  EXPECT_EQ(io.status, SerialStatus::Closed);
  EXPECT_EQ(io.bytes, 0u);
  const std::uint8_t msg[3] = {1, 2, 3};
  io = port.write(msg, sizeof msg);
  EXPECT_EQ(io.status, SerialStatus::Closed);
  EXPECT_EQ(io.bytes, 0u);
}

}  // namespace
