#include "cella/port/sim/sim_serial_link.hpp"

namespace cella::port::sim {

void SimBytePipe::put(std::uint8_t byte, Micros ready_us) {
  Slot& slot = slots_[(head_ + count_) % capacity_];
  slot.byte = byte;
  slot.ready_us = ready_us;
  ++count_;
}

std::size_t SimBytePipe::push(const std::uint8_t* data, std::size_t n) {
  const Micros ready = clock_->now_us() + faults_.delay_us;
  if (n > 0u && rng_.chance_ppm(faults_.garbage_ppm)) {
    const std::uint32_t longest = faults_.garbage_max == 0u ? 1u : faults_.garbage_max;
    const std::size_t len = 1u + rng_.below(longest);
    if (capacity_ - count_ >= len) {
      ++stats_.garbage_bursts;
      stats_.garbage_bytes += len;
      for (std::size_t i = 0; i < len; ++i) put(static_cast<std::uint8_t>(rng_.below(256u)), ready);
    }
  }
  std::size_t taken = 0u;
  // Lost bytes take no room, so a lossy link may accept more than its free space.
  while (taken < n) {
    if (rng_.chance_ppm(faults_.loss_ppm)) {
      ++stats_.lost;
    } else {
      if (count_ == capacity_) break;
      std::uint8_t byte = data[taken];
      if (rng_.chance_ppm(faults_.corrupt_ppm)) {
        ++stats_.corrupted;
        byte = static_cast<std::uint8_t>(byte ^ (1u << rng_.below(8u)));
      }
      put(byte, ready);
    }
    ++taken;
  }
  stats_.bytes_in += taken;
  return taken;
}

std::size_t SimBytePipe::pop(std::uint8_t* out, std::size_t capacity) {
  const Micros now = clock_->now_us();
  std::size_t n = 0u;
  while (n < capacity && count_ > 0u && slots_[head_].ready_us <= now) {
    out[n++] = slots_[head_].byte;
    head_ = (head_ + 1u) % capacity_;
    --count_;
  }
  return n;
}

SerialIo SimSerialEnd::write(const std::uint8_t* data, std::size_t n) {
  SerialIo io;
  if (*closed_) {
    io.status = SerialStatus::Closed;
    return io;
  }
  io.bytes = tx_->push(data, n);
  counters_.bytes_written += io.bytes;
  if (io.bytes < n) ++counters_.partial_writes;
  return io;
}

SerialIo SimSerialEnd::read(std::uint8_t* out, std::size_t capacity) {
  SerialIo io;
  io.bytes = rx_->pop(out, capacity);
  counters_.bytes_read += io.bytes;
  // Closed only once everything already sent has been read.
  if (io.bytes == 0u && *closed_ && rx_->count_ == 0u) io.status = SerialStatus::Closed;
  return io;
}

void SimSerialEnd::close() {
  *closed_ = true;
}

}  // namespace cella::port::sim
