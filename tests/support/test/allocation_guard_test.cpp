// The guard behind every "does not allocate" assertion, shown to count what it claims: each kind
// of allocation a sample path could make is counted exactly once, a freed block is still counted
// (it counts allocations, not live memory), another thread's allocations are not, and plain
// malloc (which Eigen's dynamic-size matrices use) is outside what it sees.
#include "pendant/testing/allocation_guard.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

using pendant::testing::AllocationGuard;

namespace {
// Keeps the compiler from eliding a new/delete pair ([expr.new] allows it), as a benchmark would.
template <typename T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

struct alignas(64) Overaligned {
  double x[8];
};
}  // namespace

TEST(AllocationGuard, CountsEachKindOfAllocationOnce) {
  {
    AllocationGuard g;
    int* p = new int(3);
    escape(p);
    delete p;
    EXPECT_EQ(g.allocations(), 1U) << "new / delete";
  }
  {
    AllocationGuard g;
    double* a = new double[100];
    escape(a);
    delete[] a;
    EXPECT_EQ(g.allocations(), 1U) << "new[]";
  }
  {
    AllocationGuard g;
    auto* o = new Overaligned{};
    escape(o);
    delete o;
    EXPECT_EQ(g.allocations(), 1U) << "aligned new (alignas(64))";
  }
  {
    AllocationGuard g;
    int* p = new (std::nothrow) int(1);
    escape(p);
    delete p;
    EXPECT_EQ(g.allocations(), 1U) << "nothrow new";
  }
  {
    AllocationGuard g;
    std::vector<double> v(1000);
    escape(v.data());
    EXPECT_EQ(g.allocations(), 1U) << "std::vector";
  }
  {
    AllocationGuard g;
    std::string s(200, 'x');  // beyond the small-string buffer
    escape(s.data());
    EXPECT_EQ(g.allocations(), 1U) << "std::string";
  }
  {
    AllocationGuard g;
    auto sp = std::make_shared<std::array<double, 64>>();
    escape(sp.get());
    EXPECT_EQ(g.allocations(), 1U) << "std::make_shared";
  }
}

TEST(AllocationGuard, CountsAllocationsNotLiveBlocksAndNothingWithoutThem) {
  AllocationGuard g;
  EXPECT_EQ(g.allocations(), 0U);
  for (int i = 0; i < 5; ++i) {
    int* p = new int(i);
    escape(p);
    delete p;
  }
  EXPECT_EQ(g.allocations(), 5U);
  std::vector<double> v;
  v.reserve(10);                                // 1
  for (int i = 0; i < 10; ++i) v.push_back(i);  // within capacity: none
  EXPECT_EQ(g.allocations(), 6U);
}

TEST(AllocationGuard, OtherThreadsDoNotCount) {
  AllocationGuard g;
  std::size_t in_thread = 0;
  std::thread t([&] {
    AllocationGuard tg;
    std::vector<int> v(100);
    escape(v.data());
    in_thread = tg.allocations();
  });
  t.join();
  EXPECT_EQ(in_thread, 1U) << "the other thread counts its own";
  // std::thread's own state is allocated by this thread: at most that; the vector is not here.
  EXPECT_LE(g.allocations(), 1U);
}

TEST(AllocationGuard, DoesNotSeePlainMalloc) {
  // A limit of the guard, stated so that nobody relies on it for malloc-based code (Eigen's
  // dynamic-size matrices allocate with malloc; the sample paths use fixed-size ones).
  AllocationGuard g;
  void* p = std::malloc(64);
  escape(p);
  std::free(p);
  EXPECT_EQ(g.allocations(), 0U);
}
