// Counts heap allocations made by the current thread, for tests that assert a control step does
// not allocate (Drake's LimitMalloc idea). Linking pendant::allocation_guard replaces the global
// operator new/delete of the test binary; the counter is per thread, so gtest's own allocations on
// other threads do not interfere. It sees every operator new (plain, array, aligned, nothrow: what
// the standard library's containers, strings, std::function and make_shared use), not malloc:
// Eigen's dynamic-size matrices allocate with malloc, so code under such an assertion uses fixed-
// size Eigen types. allocation_guard_test shows each kind counted once.
//
//   pendant::testing::AllocationGuard guard;   // starts counting
//   controller.step(...);
//   EXPECT_EQ(guard.allocations(), 0u);
#pragma once

#include <cstddef>

namespace pendant::testing {

/// Number of operator new calls made by this thread since the program started.
std::size_t thread_allocation_count() noexcept;

class AllocationGuard {
 public:
  AllocationGuard() noexcept : start_(thread_allocation_count()) {}
  /// Allocations made by this thread since the guard was created.
  std::size_t allocations() const noexcept { return thread_allocation_count() - start_; }

 private:
  std::size_t start_;
};

}  // namespace pendant::testing
