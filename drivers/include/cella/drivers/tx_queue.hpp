// A byte queue between a driver and a SerialStream that may accept only part of a write.
// Whole messages go in or nothing does; flush() hands out what the stream takes. No heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cella/port/serial_stream.hpp"

namespace cella::drivers {

template <std::size_t Capacity>
class TxQueue {
 public:
  /// Appends n bytes if they all fit; false (queue unchanged) otherwise. O(n).
  bool push(const std::uint8_t* data, std::size_t n) {
    if (Capacity - size_ < n) return false;
    if (head_ + size_ + n > Capacity) compact();
    std::memcpy(buf_ + head_ + size_, data, n);
    size_ += n;
    return true;
  }
  /// Writes as much as the stream accepts. Never blocks; O(bytes written).
  port::SerialStatus flush(port::SerialStream& stream) {
    while (size_ > 0) {
      const port::SerialIo io = stream.write(buf_ + head_, size_);
      head_ += io.bytes;
      size_ -= io.bytes;
      if (io.status != port::SerialStatus::Ok) return io.status;
      if (io.bytes == 0) break;  // stream full: the rest waits for the next flush
    }
    if (size_ == 0) head_ = 0;
    return port::SerialStatus::Ok;
  }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  void compact() {
    if (size_ > 0) std::memmove(buf_, buf_ + head_, size_);
    head_ = 0;
  }
  std::uint8_t buf_[Capacity] = {};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace cella::drivers
