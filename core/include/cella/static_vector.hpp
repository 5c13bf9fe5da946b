// A vector whose capacity is part of its type (as etl::vector<T, N>): storage inside the
// object, never on the heap. push_back on a full vector returns false and changes nothing.
#pragma once

#include <cstddef>

namespace cella {

template <class T, std::size_t Capacity>
class StaticVector {
  static_assert(Capacity > 0, "StaticVector needs a capacity");

 public:
  static constexpr std::size_t capacity() { return Capacity; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] bool full() const { return size_ == Capacity; }

  /// Appends a copy of `value`. O(1). Returns false (and leaves the vector unchanged) when full.
  [[nodiscard]] bool push_back(const T& value) {
    if (size_ == Capacity) return false;
    items_[size_++] = value;
    return true;
  }
  /// Removes the last element if any. O(1).
  void pop_back() {
    if (size_ > 0) --size_;
  }
  /// Forgets every element. O(1).
  void clear() { size_ = 0; }

  T& operator[](std::size_t i) { return items_[i]; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  T* begin() { return items_; }
  T* end() { return items_ + size_; }
  const T* begin() const { return items_; }
  const T* end() const { return items_ + size_; }
  T& back() { return items_[size_ - 1]; }
  const T& back() const { return items_[size_ - 1]; }

 private:
  T items_[Capacity]{};
  std::size_t size_ = 0;
};

}  // namespace cella
