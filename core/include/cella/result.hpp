// Errors are values: a function that can fail returns Result<T, E> (or just an error enum).
// No exceptions, no heap; T must be default-constructible and copyable.
#pragma once

#include <utility>

namespace cella {

template <class T, class E>
class Result {
 public:
  /// A success holding `value`. O(copy of T).
  static Result ok(T value) { return Result(std::move(value), E{}, true); }
  /// A failure with `error`; the value is default-constructed and must not be used. O(1).
  static Result fail(E error) { return Result(T{}, error, false); }

  [[nodiscard]] bool has_value() const { return ok_; }
  explicit operator bool() const { return ok_; }
  /// The value; only meaningful when has_value().
  [[nodiscard]] const T& value() const { return value_; }
  [[nodiscard]] T& value() { return value_; }
  /// The error; E{} on success.
  [[nodiscard]] E error() const { return error_; }

 private:
  Result(T value, E error, bool ok) : value_(std::move(value)), error_(error), ok_(ok) {}
  T value_;
  E error_;
  bool ok_;
};

}  // namespace cella
