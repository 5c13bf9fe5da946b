// A full-duplex byte link between two SerialStream ends, with fault injection per direction:
// byte loss, garbage bursts, single-bit corruption and delay. No heap:
// SimSerialLink<kCapacity> holds two rings of kCapacity bytes.
//
// Semantics:
// - write() accepts as many bytes as fit in the direction's ring (a partial write is counted
//   in the writer's partial_writes) and never blocks;
// - each accepted byte is lost with loss_ppm, flipped in one bit with corrupt_ppm; before the
//   bytes of a write, with garbage_ppm a burst of 1..garbage_max random bytes is inserted (if
//   it fits); every byte becomes readable delay_us after the write (on the link's clock);
// - close() on one end: the other end still reads what was already sent, then gets Closed;
//   writes to or from a closed link return Closed.
// Faults come from a SimRandom per direction seeded at construction: same seed, same faults.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"
#include "cella/port/sim/sim_random.hpp"

namespace cella::port::sim {

struct SerialFaults {
  std::uint32_t loss_ppm = 0u;     ///< each byte is lost with this probability
  std::uint32_t corrupt_ppm = 0u;  ///< each byte gets one random bit flipped
  std::uint32_t garbage_ppm = 0u;  ///< each write is preceded by a garbage burst
  std::uint8_t garbage_max = 8u;   ///< longest garbage burst, bytes (>= 1)
  Micros delay_us = 0u;            ///< latency from write() to the byte being readable
};

/// What one direction of the link did to the bytes written into it.
struct SerialLinkStats {
  std::uint64_t bytes_in = 0u;        ///< bytes accepted from the writer
  std::uint64_t lost = 0u;            ///< of those, lost by loss_ppm
  std::uint64_t corrupted = 0u;       ///< of those, with a bit flipped
  std::uint64_t garbage_bytes = 0u;   ///< garbage bytes inserted
  std::uint32_t garbage_bursts = 0u;  ///< garbage bursts inserted
};

/// One direction: a ring of bytes with their ready times. Storage is given by SimSerialLink.
class SimBytePipe {
 public:
  struct Slot {
    std::uint8_t byte = 0u;
    Micros ready_us = 0u;
  };
  void set_faults(const SerialFaults& faults) { faults_ = faults; }
  [[nodiscard]] const SerialFaults& faults() const { return faults_; }
  [[nodiscard]] const SerialLinkStats& stats() const { return stats_; }
  /// Bytes held (including those still delayed). O(1).
  [[nodiscard]] std::size_t queued() const { return count_; }

 private:
  template <std::size_t>
  friend class SimSerialLink;
  friend class SimSerialEnd;
  void attach(Clock* clock, Slot* slots, std::size_t capacity, std::uint64_t seed) {
    clock_ = clock;
    slots_ = slots;
    capacity_ = capacity;
    rng_ = SimRandom(seed);
  }
  /// Accepts up to n bytes; returns how many were taken. O(n + garbage).
  std::size_t push(const std::uint8_t* data, std::size_t n);
  /// Pops up to capacity ready bytes. O(bytes popped).
  std::size_t pop(std::uint8_t* out, std::size_t capacity);
  void put(std::uint8_t byte, Micros ready_us);

  Clock* clock_ = nullptr;
  Slot* slots_ = nullptr;
  std::size_t capacity_ = 0u;
  std::size_t head_ = 0u;
  std::size_t count_ = 0u;
  SimRandom rng_{};
  SerialFaults faults_{};
  SerialLinkStats stats_{};
};

/// One end of a SimSerialLink. Use it through the SerialStream interface.
class SimSerialEnd final : public SerialStream {
 public:
  /// Never blocks. O(n).
  SerialIo write(const std::uint8_t* data, std::size_t n) override;
  /// Never blocks. O(bytes read).
  SerialIo read(std::uint8_t* out, std::size_t capacity) override;
  /// O(1).
  SerialCounters counters() const override { return counters_; }
  /// Hangs up this end (the peer sees Closed after draining). O(1).
  void close();
  /// The direction this end writes into (its faults and stats). O(1).
  SimBytePipe& outgoing() { return *tx_; }

 private:
  template <std::size_t>
  friend class SimSerialLink;
  void attach(SimBytePipe* tx, SimBytePipe* rx, bool* closed) {
    tx_ = tx;
    rx_ = rx;
    closed_ = closed;
  }
  SimBytePipe* tx_ = nullptr;
  SimBytePipe* rx_ = nullptr;
  bool* closed_ = nullptr;
  SerialCounters counters_{};
};

/// Two ends a() and b(); a() writes into a_to_b(), b() into b_to_a().
template <std::size_t kCapacity>
class SimSerialLink {
  static_assert(kCapacity >= 1, "a link needs room for at least one byte");

 public:
  /// O(kCapacity) to zero the rings; `seed` fixes both directions' fault sequences.
  explicit SimSerialLink(Clock& clock, std::uint64_t seed = 1u) {
    ab_.attach(&clock, ab_slots_, kCapacity, seed);
    ba_.attach(&clock, ba_slots_, kCapacity, seed ^ 0xA5A5A5A5A5A5A5A5ull);
    a_.attach(&ab_, &ba_, &closed_);
    b_.attach(&ba_, &ab_, &closed_);
  }
  SimSerialLink(const SimSerialLink&) = delete;
  SimSerialLink& operator=(const SimSerialLink&) = delete;

  SimSerialEnd& a() { return a_; }
  SimSerialEnd& b() { return b_; }
  SimBytePipe& a_to_b() { return ab_; }
  SimBytePipe& b_to_a() { return ba_; }
  [[nodiscard]] bool closed() const { return closed_; }

 private:
  SimBytePipe ab_, ba_;
  SimSerialEnd a_, b_;
  bool closed_ = false;
  SimBytePipe::Slot ab_slots_[kCapacity];
  SimBytePipe::Slot ba_slots_[kCapacity];
};

}  // namespace cella::port::sim
