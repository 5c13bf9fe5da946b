// Per-search node storage for the grid searches: a dense array with generation stamps for
// grids up to kDenseLimit cells (O(1) clear), an open-addressing hash with stamps for the large
// 3-D Warframe boxes (tens of millions of voxels, of which a search touches few). Host only.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cella/baselines/grid.hpp"

namespace cella::baselines {

template <class V>
class NodeTable {
 public:
  static constexpr CellIndex kDenseLimit = CellIndex{1} << 24;

  explicit NodeTable(CellIndex cells) : dense_(cells <= kDenseLimit) {
    if (dense_) {
      values_.resize(cells);
      stamps_.assign(cells, 0);
    } else {
      rehash(1u << 16);
    }
  }

  /// Forget every entry. O(1) (amortised; O(capacity) once per 2^32 clears).
  void clear() {
    if (++stamp_ == 0) {
      std::fill(stamps_.begin(), stamps_.end(), 0u);
      stamp_ = 1;
    }
    size_ = 0;
  }

  /// The entry for k, or nullptr. O(1) expected.
  V* find(CellIndex k) {
    if (dense_) return stamps_[k] == stamp_ ? &values_[k] : nullptr;
    std::size_t i = slot(k);
    while (stamps_[i] == stamp_) {
      if (keys_[i] == k) return &values_[i];
      i = (i + 1) & mask_;
    }
    return nullptr;
  }

  /// The entry for k, default-constructed if new (sets `inserted`). O(1) expected; a hash
  /// table doubles when 1/2 full.
  V& get(CellIndex k, bool& inserted) {
    inserted = false;
    if (dense_) {
      if (stamps_[k] != stamp_) {
        stamps_[k] = stamp_;
        values_[k] = V{};
        inserted = true;
        ++size_;
      }
      return values_[k];
    }
    if (2 * (size_ + 1) > stamps_.size()) rehash(stamps_.size() * 2);
    std::size_t i = slot(k);
    while (stamps_[i] == stamp_) {
      if (keys_[i] == k) return values_[i];
      i = (i + 1) & mask_;
    }
    stamps_[i] = stamp_;
    keys_[i] = k;
    values_[i] = V{};
    inserted = true;
    ++size_;
    return values_[i];
  }

  [[nodiscard]] std::size_t size() const { return size_; }
  /// Bytes held (capacity, not use).
  [[nodiscard]] std::size_t bytes() const {
    return values_.capacity() * sizeof(V) + stamps_.capacity() * sizeof(std::uint32_t) +
           keys_.capacity() * sizeof(CellIndex);
  }

 private:
  std::size_t slot(CellIndex k) const {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return std::size_t(k) & mask_;
  }

  void rehash(std::size_t capacity) {
    std::vector<CellIndex> old_keys;
    std::vector<V> old_values;
    std::vector<std::uint32_t> old_stamps;
    old_keys.swap(keys_);
    old_values.swap(values_);
    old_stamps.swap(stamps_);
    keys_.assign(capacity, 0);
    values_.assign(capacity, V{});
    stamps_.assign(capacity, 0);
    mask_ = capacity - 1;
    const std::uint32_t old_stamp = stamp_;
    stamp_ = 1;
    size_ = 0;
    for (std::size_t i = 0; i < old_stamps.size(); ++i) {
      if (old_stamps[i] != old_stamp) continue;
      bool ins;
      get(old_keys[i], ins) = old_values[i];
    }
  }

  bool dense_;
  std::vector<V> values_;
  std::vector<std::uint32_t> stamps_;
  std::vector<CellIndex> keys_;
  std::uint32_t stamp_ = 1;
  std::size_t size_ = 0;
  std::size_t mask_ = 0;
};

}  // namespace cella::baselines
