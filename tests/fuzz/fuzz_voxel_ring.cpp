// Fuzzes VoxelRing::insert() and recentre() with arbitrary floats: NaN, Inf, huge, denormal
// points and origins, and an occasional fuzzed resolution. Checks after every call:
//   - an error leaves the map exactly as it was (voxel counts and a checksum of every slot);
//   - a batch whose points are all non-finite writes nothing and counts all as rejected;
//   - stats add up (rejected + beyond_range <= points) and the state counts sum to the window.
// Input: byte 0 flags, then 12-byte float triples: origin, then points; every 64th triple is
// a recentre target instead.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cella/voxel_ring.hpp"

namespace {

using Map = cella::VoxelRing<32, 32, 16>;
Map map;  // static storage (the brief's rule for large windows)

std::uint64_t checksum(const Map& m) {
  std::uint64_t h = 1469598103934665603ull;
  const cella::VoxelKey o = m.window_origin();
  for (std::int32_t z = 0; z < 16; ++z)
    for (std::int32_t y = 0; y < 32; ++y)
      for (std::int32_t x = 0; x < 32; ++x) {
        const auto v = static_cast<std::uint8_t>(m.log_odds_q({o.x + x, o.y + y, o.z + z}));
        h = (h ^ v) * 1099511628211ull;
      }
  return h;
}

void check_counts(const Map& m) {
  const std::uint64_t sum = std::uint64_t{m.count(cella::Occupancy::Occupied)} +
                            m.count(cella::Occupancy::Free) + m.count(cella::Occupancy::Unknown);
  if (sum != 32u * 32u * 16u) std::abort();
}

cella::Vec3 read_vec(const std::uint8_t* p) {
  float f[3];
  std::memcpy(f, p, sizeof f);
  return {f[0], f[1], f[2]};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 + 12) return 0;
  const std::uint8_t flags = data[0];
  float res = 0.1f;
  if (flags & 0x80u) std::memcpy(&res, data + 1, sizeof res);  // the origin's x doubles as one
  if (map.configure(res, cella::MapParams{}, cella::Vec3::Zero()) != cella::MapError::None) {
    if (map.configure(0.1f, cella::MapParams{}, cella::Vec3::Zero()) != cella::MapError::None) std::abort();
  }
  const cella::Vec3 origin = read_vec(data + 1);
  data += 13;
  size -= 13;
  constexpr std::size_t kMaxPoints = 256;
  cella::Vec3 pts[kMaxPoints];
  std::size_t n = 0, triple = 0;
  bool any_finite = false;
  auto flush = [&]() {
    const std::uint64_t before = checksum(map);
    const auto r = map.insert(origin, pts, n);
    if ((!r.has_value() || !any_finite) && checksum(map) != before) std::abort();
    if (r.has_value()) {
      const cella::InsertStats& s = r.value();
      if (s.points != n || s.rejected + s.beyond_range > s.points) {
        fprintf(stderr, "res %g points %u rejected %u beyond %u\n", double(res), s.points, s.rejected,
                s.beyond_range);
        std::abort();
      }
      if (!any_finite && s.rejected != n) std::abort();
    }
    check_counts(map);
    n = 0;
    any_finite = false;
  };
  for (; size >= 12; data += 12, size -= 12, ++triple) {
    const cella::Vec3 v = read_vec(data);
    if (triple % 64 == 63) {
      flush();
      const std::uint64_t before = checksum(map);
      const auto r = map.recentre(v);
      if (!r.has_value() && checksum(map) != before) std::abort();
      check_counts(map);
      continue;
    }
    pts[n++] = v;
    any_finite = any_finite || cella::all_finite(v);
    if (n == kMaxPoints) flush();
  }
  flush();
  // Queries on whatever came in answer a state, never crash.
  (void)map.around(origin, 0.3f);
  (void)map.along(origin, origin + cella::Vec3(1.0f, 1.0f, 0.0f), 0.3f);
  return 0;
}
