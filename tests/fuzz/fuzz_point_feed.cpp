// Any bytes into the UDP point-feed decoder: it never crashes, accepts only well-formed
// datagrams of finite points, and an accepted datagram re-encodes to the identical bytes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cella/drivers/point_feed.hpp"

using namespace cella::drivers;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cella::Vec3 points[PointFeed::kMaxPoints];
  static std::uint8_t again[PointFeed::kMaxDatagramBytes];
  PointBatchHeader h;
  if (decode_point_feed(data, size, h, points, PointFeed::kMaxPoints) != PointFeedError::None) return 0;
  if (h.count == 0 || size != PointFeed::kHeaderBytes + PointFeed::kPointBytes * h.count) std::abort();
  if (!cella::all_finite(h.origin)) std::abort();
  for (std::size_t i = 0; i < h.count; ++i) {
    if (!cella::all_finite(points[i])) std::abort();
  }
  const std::size_t n = encode_point_feed(h, points, h.count, again, sizeof again);
  // -0.0f and +0.0f, and NaN payloads, cannot occur here (finite only), so bytes match exactly.
  if (n != size || std::memcmp(again, data, size) != 0) std::abort();
  return 0;
}
