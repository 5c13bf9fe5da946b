// Deterministic pseudo-random numbers for fault injection: the same seed gives the same
// faults on every platform (integer only, no libc rand).
#pragma once

#include <cstdint>

namespace cella::port::sim {

/// SplitMix64 (Steele, Lea, Flood 2014): 64-bit state, full period, good enough for faults.
class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed = 1u) : state_(seed) {}

  /// Next 64 random bits. O(1).
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, bound); 0 when bound is 0. O(1). (Modulo bias is irrelevant for faults.)
  std::uint32_t below(std::uint32_t bound) {
    return bound == 0u ? 0u : static_cast<std::uint32_t>(next() % bound);
  }
  /// True with probability ppm / 1 000 000. Draws no number when ppm is 0, so turning a fault
  /// off leaves the rest of the random sequence as it was. O(1).
  bool chance_ppm(std::uint32_t ppm) { return ppm != 0u && below(1000000u) < ppm; }

 private:
  std::uint64_t state_;
};

}  // namespace cella::port::sim
