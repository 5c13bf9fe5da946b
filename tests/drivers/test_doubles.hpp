// Small in-memory test doubles for the port interfaces (port/sim holds the simulator's; these
// are enough for the drivers' own tests). No allocation after construction,
// so a driver call that writes into them can run under the allocation guard.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"

namespace cella::test {

class ManualClock final : public port::Clock {
 public:
  port::Micros now_us() override { return now; }
  void sleep_until_us(port::Micros deadline) override {
    if (deadline > now) now = deadline;
  }
  port::Micros now = 0;
};

/// A bounded one-way byte channel.
template <std::size_t N = 65536>
class ByteChannel {
 public:
  std::size_t write(const std::uint8_t* d, std::size_t n) {
    std::size_t k = 0;
    while (k < n && size_ < N) {
      buf_[(head_ + size_) % N] = d[k++];
      ++size_;
    }
    return k;
  }
  std::size_t read(std::uint8_t* out, std::size_t cap) {
    std::size_t k = 0;
    while (k < cap && size_ > 0) {
      out[k++] = buf_[head_];
      head_ = (head_ + 1) % N;
      --size_;
    }
    return k;
  }
  std::size_t size() const { return size_; }

 private:
  std::array<std::uint8_t, N> buf_{};
  std::size_t head_ = 0, size_ = 0;
};

/// One end of a full-duplex serial link; `max_write` limits each write (partial writes).
class SerialEnd final : public port::SerialStream {
 public:
  SerialEnd(ByteChannel<>& rx, ByteChannel<>& tx) : rx_(rx), tx_(tx) {}
  port::SerialIo write(const std::uint8_t* data, std::size_t n) override {
    if (closed) return {0, port::SerialStatus::Closed};
    const std::size_t offer = n < max_write ? n : max_write;
    const std::size_t k = tx_.write(data, offer);
    c_.bytes_written += k;
    if (k < n) ++c_.partial_writes;
    return {k, port::SerialStatus::Ok};
  }
  port::SerialIo read(std::uint8_t* out, std::size_t cap) override {
    const std::size_t k = rx_.read(out, cap);
    c_.bytes_read += k;
    return {k, port::SerialStatus::Ok};
  }
  port::SerialCounters counters() const override { return c_; }
  std::size_t max_write = 1u << 30;
  bool closed = false;

 private:
  ByteChannel<>& rx_;
  ByteChannel<>& tx_;
  port::SerialCounters c_;
};

/// A CAN bus that records what is sent and hands out queued frames.
class RecordingCanBus final : public port::CanBus {
 public:
  static constexpr std::size_t kCap = 4096;
  port::CanResult send(const port::CanFrame& f) override {
    if (!f.valid()) return port::CanResult::InvalidFrame;
    if (full_after_ != 0 && sent_count >= full_after_) {
      ++c_.dropped;
      return port::CanResult::WouldBlock;
    }
    if (sent_count < kCap) sent[sent_count] = f;
    ++sent_count;
    ++c_.sent;
    return port::CanResult::Ok;
  }
  port::CanResult receive(port::CanFrame& out) override {
    if (rx_head == rx_count) return port::CanResult::WouldBlock;
    out = rx[rx_head++];
    ++c_.received;
    return port::CanResult::Ok;
  }
  port::CanState state() const override { return port::CanState::ErrorActive; }
  port::CanCounters counters() const override { return c_; }
  void inject(const port::CanFrame& f) {
    if (rx_count < kCap) rx[rx_count++] = f;
  }
  void refuse_after(std::size_t n) { full_after_ = n; }

  std::array<port::CanFrame, kCap> sent{};
  std::size_t sent_count = 0;
  std::array<port::CanFrame, kCap> rx{};
  std::size_t rx_count = 0, rx_head = 0;

 private:
  std::size_t full_after_ = 0;
  port::CanCounters c_;
};

}  // namespace cella::test
