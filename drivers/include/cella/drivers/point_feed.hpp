// The depth-point datagram that cella_node takes on a local UDP port, so a ZED SDK or ROS
// bridge process can feed the map. Little-endian, IEEE float32, world frame ENU, metres:
//
//   offset size field
//   0      4    magic "CPF1"
//   4      4    sequence number (uint32; wraps)
//   8      8    timestamp_us (uint64; the sensor's capture time on the vehicle's clock)
//   16     12   sensor origin x, y, z (float32 x3)
//   28     2    point count n (uint16), 1 <= n <= kMaxPoints
//   30     2    reserved, must be 0
//   32     12n  points x, y, z (float32 x3 each)
//
// A datagram is exactly 32 + 12n bytes. Anything else is rejected whole, before any point
// reaches the map: decode() checks everything first and writes nothing on failure.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/geometry.hpp"

namespace cella::drivers {

struct PointFeed {
  static constexpr std::size_t kHeaderBytes = 32;
  static constexpr std::size_t kPointBytes = 12;
  /// One datagram fits a 64 KiB UDP payload (65507 bytes) with room to spare.
  static constexpr std::size_t kMaxPoints = 4096;
  static constexpr std::size_t kMaxDatagramBytes = kHeaderBytes + kPointBytes * kMaxPoints;
};

enum class PointFeedError : std::uint8_t {
  None,
  TooShort,        ///< fewer than 32 bytes
  TooLong,         ///< more than kMaxDatagramBytes
  BadMagic,        ///< not "CPF1"
  BadReserved,     ///< reserved field not zero
  BadCount,        ///< n == 0 or n > kMaxPoints or n > the caller's capacity
  LengthMismatch,  ///< size != 32 + 12n
  NonFinite,       ///< a NaN or Inf in the origin or a point
};

struct PointBatchHeader {
  std::uint32_t sequence = 0;
  std::uint64_t timestamp_us = 0;
  Vec3 origin = Vec3::Zero();
  std::uint16_t count = 0;
};

/// Decodes one datagram into `header` and `points[0..count)`. `capacity` is the length of
/// `points`. On any error returns it and writes nothing to `header` or `points`.
/// O(size): one validation pass, then one copy pass. Never allocates.
PointFeedError decode_point_feed(const std::uint8_t* data, std::size_t size, PointBatchHeader& header,
                                 Vec3* points, std::size_t capacity);

/// Encodes a datagram (for tests, tools and the simulator's feeder). Returns the number of
/// bytes written, or 0 when `count` is 0 or above kMaxPoints, `out_capacity` is too small,
/// or a value is not finite. O(count).
std::size_t encode_point_feed(const PointBatchHeader& header, const Vec3* points, std::size_t count,
                              std::uint8_t* out, std::size_t out_capacity);

}  // namespace cella::drivers
