// SHA-256 (FIPS 180-4), streaming, for MAVLink 2 message signing. No heap; the state is
// 108 bytes inside the object. update() is O(n); finish() is O(1) (one or two blocks).
#pragma once

#include <cstddef>
#include <cstdint>

namespace cella::drivers {

class Sha256 {
 public:
  static constexpr std::size_t kDigestBytes = 32;

  Sha256() { reset(); }
  /// Starts a new message. O(1).
  void reset();
  /// Adds n bytes of message. O(n).
  void update(const std::uint8_t* data, std::size_t n);
  /// Writes the 32-byte digest and resets. O(1).
  void finish(std::uint8_t digest[kDigestBytes]);

 private:
  void compress(const std::uint8_t block[64]);
  std::uint32_t h_[8];
  std::uint8_t block_[64];
  std::uint64_t total_bytes_;
  std::size_t fill_;
};

}  // namespace cella::drivers
