// Host allocation guard for tests. Every global operator new and every malloc/calloc/realloc
// made by code linked into a test executable is counted (operator new is replaced; the C
// allocators are wrapped with ld --wrap). A guarded scope that allocated fails the test.
#pragma once

#include <cstddef>

namespace cella::test {

/// Allocations made by this process since it started (all threads).
std::size_t allocation_count();

/// Counts the allocations made while it lives.
class AllocationCounter {
 public:
  AllocationCounter() : start_(allocation_count()) {}
  [[nodiscard]] std::size_t allocations() const { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

/// Fails the current GoogleTest test if anything allocated while it lived. Also turns off
/// Eigen's run-time malloc permission (EIGEN_RUNTIME_NO_MALLOC), so a hidden Eigen
/// temporary asserts in debug builds.
class AllocationGuard {
 public:
  explicit AllocationGuard(const char* what = "guarded scope");
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;
  [[nodiscard]] std::size_t allocations() const { return counter_.allocations(); }

 private:
  const char* what_;
  AllocationCounter counter_;
};

}  // namespace cella::test
