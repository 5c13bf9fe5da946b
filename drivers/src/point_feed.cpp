#include "cella/drivers/point_feed.hpp"

#include "cella/drivers/byte_order.hpp"

#include <cmath>
#include <cstring>

namespace cella::drivers {
namespace {

Vec3 get_vec3(const std::uint8_t* p) {
  return Vec3(get_f32_le(p), get_f32_le(p + 4), get_f32_le(p + 8));
}
void put_vec3(std::uint8_t* p, const Vec3& v) {
  for (int i = 0; i < 3; ++i) put_f32_le(p + 4 * i, v(i));
}

constexpr std::uint8_t kMagic[4] = {'C', 'P', 'F', '1'};

}  // namespace

PointFeedError decode_point_feed(const std::uint8_t* data, std::size_t size, PointBatchHeader& header,
                                 Vec3* points, std::size_t capacity) {
  if (data == nullptr || size < PointFeed::kHeaderBytes) return PointFeedError::TooShort;
  if (size > PointFeed::kMaxDatagramBytes) return PointFeedError::TooLong;
  if (std::memcmp(data, kMagic, sizeof kMagic) != 0) return PointFeedError::BadMagic;
  if (get_u16_le(data + 30) != 0u) return PointFeedError::BadReserved;
  const std::size_t n = get_u16_le(data + 28);
  if (n == 0 || n > PointFeed::kMaxPoints || n > capacity || points == nullptr)
    return PointFeedError::BadCount;
  if (size != PointFeed::kHeaderBytes + PointFeed::kPointBytes * n) return PointFeedError::LengthMismatch;
  // Validate every value before writing anything, so a bad datagram leaves no trace.
  for (std::size_t off = 16; off < size; off += 4) {
    if (off == 28) off = 32;
    if (!std::isfinite(get_f32_le(data + off))) return PointFeedError::NonFinite;
  }
  header.sequence = get_u32_le(data + 4);
  header.timestamp_us = get_u64_le(data + 8);
  header.origin = get_vec3(data + 16);
  header.count = static_cast<std::uint16_t>(n);
  for (std::size_t i = 0; i < n; ++i)
    points[i] = get_vec3(data + PointFeed::kHeaderBytes + PointFeed::kPointBytes * i);
  return PointFeedError::None;
}

std::size_t encode_point_feed(const PointBatchHeader& header, const Vec3* points, std::size_t count,
                              std::uint8_t* out, std::size_t out_capacity) {
  const std::size_t size = PointFeed::kHeaderBytes + PointFeed::kPointBytes * count;
  if (count == 0 || count > PointFeed::kMaxPoints || points == nullptr || out == nullptr ||
      out_capacity < size) {
    return 0;
  }
  if (!all_finite(header.origin)) return 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (!all_finite(points[i])) return 0;
  }
  std::memcpy(out, kMagic, sizeof kMagic);
  put_u32_le(out + 4, header.sequence);
  put_u64_le(out + 8, header.timestamp_us);
  put_vec3(out + 16, header.origin);
  put_u16_le(out + 28, static_cast<std::uint16_t>(count));
  put_u16_le(out + 30, 0);
  for (std::size_t i = 0; i < count; ++i)
    put_vec3(out + PointFeed::kHeaderBytes + PointFeed::kPointBytes * i, points[i]);
  return size;
}

}  // namespace cella::drivers
