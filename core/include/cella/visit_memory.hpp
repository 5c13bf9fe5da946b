// Visit memory for Cell A*: how often the vehicle has entered each lattice cell in this
// mission, so J can be raised where it has already been (CellSearchConfig::visit_weight).
// Greedy Cell A* oscillates at pockets (two cells of nearly equal J, the vehicle alternates) and
// walks straight back into a dead end an escape just left; a count that grows on every entry
// makes a revisited cell dearer until the vehicle tries elsewhere (LRTA*-style learning, bounded).
//
// The table is keyless: Slots saturating 8-bit counts indexed by a hash of the cell
// (floor(p / grid) per axis, world frame). Two cells that share a slot share a count, so in a
// long mission an unrelated cell can carry a spurious penalty; with Slots well above the cells a
// mission visits (8192 for the Moving AI benchmark) that is rare, and it only ever adds cost, it
// never makes an occupied node valid. An entry is counted when the vehicle's cell differs from
// the previous step's cell, so holding (escape search, NoPath) or a slow vehicle at a high
// control rate does not inflate the count.
//
// Memory: Slots bytes + 16. Slots = 0 disables it: an empty class, every call a no-op.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/geometry.hpp"

namespace cella {

/// The lattice-cell hashing shared by VisitMemory and LearnedCost: cell = floor(p / grid) per
/// axis (world frame, clamped, without libm so it is the same on every target), slot = a mixed
/// hash of the cell masked to a power-of-two table.
struct LatticeHash {
  struct Key {
    std::int32_t x, y, z;
  };
  static std::int32_t cell_index(float v, float inv) {
    float q = v * inv;
    if (!(q > -1.0e9f)) q = -1.0e9f;  // also maps NaN to a fixed cell
    if (q > 1.0e9f) q = 1.0e9f;
    auto i = static_cast<std::int32_t>(q);
    if (static_cast<float>(i) > q) --i;
    return i;
  }
  static Key key_of(const Vec3& p, float grid) {
    const float inv = 1.0f / grid;
    return Key{cell_index(p.x(), inv), cell_index(p.y(), inv), cell_index(p.z(), inv)};
  }
  static std::size_t slot_of(const Key& k, std::size_t slots) {
    std::uint32_t h = static_cast<std::uint32_t>(k.x) * 73856093u;
    h ^= static_cast<std::uint32_t>(k.y) * 19349663u;
    h ^= static_cast<std::uint32_t>(k.z) * 83492791u;
    h ^= h >> 16;  // mix the high bits into the index
    h *= 0x45d9f3bu;
    h ^= h >> 16;
    return static_cast<std::size_t>(h) & (slots - 1);
  }
};

template <std::size_t Slots>
class VisitMemory {
  static_assert((Slots & (Slots - 1)) == 0, "VisitMemory slots must be a power of two (or 0)");
  static_assert(Slots <= 65536, "VisitMemory slots must be at most 65536");

 public:
  static constexpr bool kEnabled = true;
  static constexpr std::size_t kSlots = Slots;

  /// Forgets every visit. O(Slots), touches only the table.
  void clear() {
    for (std::uint8_t& c : count_) c = 0;
    has_last_ = false;
  }

  /// Records the vehicle at `p` on a lattice of spacing `grid` (> 0): one more entry into its
  /// cell if that differs from the cell of the previous call. O(1); saturates at 255.
  void visit(const Vec3& p, float grid) {
    const Key k = key_of(p, grid);
    if (has_last_ && k.x == last_.x && k.y == last_.y && k.z == last_.z) return;
    last_ = k;
    has_last_ = true;
    std::uint8_t& c = count_[slot_of(k)];
    if (c < 0xFFu) ++c;
  }

  /// Entries recorded into the cell of `p` (0..255). O(1).
  [[nodiscard]] std::uint8_t count(const Vec3& p, float grid) const {
    return count_[slot_of(key_of(p, grid))];
  }

  /// The planners' visit term of J at `p`: weight x entries, counted up to `cap`; 0 when the
  /// weight is not positive. O(1).
  [[nodiscard]] float penalty(const Vec3& p, float grid, float weight, std::uint8_t cap) const {
    if (!(weight > 0.0f)) return 0.0f;
    const std::uint8_t n = count(p, grid);
    return weight * static_cast<float>(n < cap ? n : cap);
  }

 private:
  using Key = LatticeHash::Key;
  static Key key_of(const Vec3& p, float grid) { return LatticeHash::key_of(p, grid); }
  static std::size_t slot_of(const Key& k) { return LatticeHash::slot_of(k, Slots); }

  std::uint8_t count_[Slots]{};
  Key last_{0, 0, 0};
  bool has_last_ = false;
};

/// Disabled: no storage, every call a no-op (the cost is exactly zero).
template <>
class VisitMemory<0> {
 public:
  static constexpr bool kEnabled = false;
  static constexpr std::size_t kSlots = 0;
  void clear() {}
  void visit(const Vec3&, float) {}
  [[nodiscard]] std::uint8_t count(const Vec3&, float) const { return 0; }
  [[nodiscard]] float penalty(const Vec3&, float, float, std::uint8_t) const { return 0.0f; }
};

/// Learned extra cost-to-go per lattice cell for the dead-end escape search (RTAA*-style
/// learning, Koenig & Likhachev 2006): after a search whose budget ran out, every node it
/// expanded learns that reaching the goal from it costs at least f* - g (f* the least priority
/// left open), so the next search from nearby does not lead back into the same pocket and the
/// escape does not cycle between two pockets. Keyless like VisitMemory: Slots saturating 16-bit
/// values in units of `unit` metres, indexed by the cell hash; a shared slot can only raise a
/// cell's estimate (a longer detour), never make an occupied node valid.
/// Memory: 2 * Slots bytes. Slots = 0: an empty class, every call a no-op, cost() == 0.
template <std::size_t Slots>
class LearnedCost {
  static_assert((Slots & (Slots - 1)) == 0, "LearnedCost slots must be a power of two (or 0)");
  static_assert(Slots <= 65536, "LearnedCost slots must be at most 65536");

 public:
  static constexpr bool kEnabled = true;
  static constexpr std::size_t kSlots = Slots;

  /// Forgets everything. O(Slots).
  void clear() {
    for (std::uint16_t& c : extra_) c = 0;
  }
  /// Learned extra cost (metres, >= 0) of the cell of `p` on a lattice of spacing `grid`,
  /// counted in units of `unit` metres. O(1).
  [[nodiscard]] float cost(const Vec3& p, float grid, float unit) const {
    return unit * static_cast<float>(extra_[LatticeHash::slot_of(LatticeHash::key_of(p, grid), Slots)]);
  }
  /// Raises the cell's extra cost to at least `extra` metres (never lowers it). O(1).
  void raise(const Vec3& p, float grid, float unit, float extra) {
    std::uint16_t& c = extra_[LatticeHash::slot_of(LatticeHash::key_of(p, grid), Slots)];
    float q = extra / unit;
    if (!(q > 0.0f)) return;  // also NaN
    if (q > 65535.0f) q = 65535.0f;
    const auto v = static_cast<std::uint16_t>(q);  // rounds down: the estimate stays a lower bound
    if (v > c) c = v;
  }

 private:
  std::uint16_t extra_[Slots]{};
};

/// Disabled: no storage, every call a no-op.
template <>
class LearnedCost<0> {
 public:
  static constexpr bool kEnabled = false;
  static constexpr std::size_t kSlots = 0;
  void clear() {}
  [[nodiscard]] float cost(const Vec3&, float, float) const { return 0.0f; }
  void raise(const Vec3&, float, float, float) {}
};

}  // namespace cella
