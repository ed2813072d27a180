// Counts heap allocations made by the current thread, to prove that a control or physics step
// allocates nothing (Drake-style "LimitMalloc"). Linking supertwist_test_support replaces the
// global operator new/delete for the whole test executable.
#pragma once

#include <cstdint>

namespace supertwist::test {

/// Number of calls to operator new (all forms) made by this thread since it started.
std::uint64_t thread_allocation_count() noexcept;

/// Counts the allocations made by this thread between construction and count().
class AllocationCounter {
 public:
  AllocationCounter() noexcept : start_(thread_allocation_count()) {}
  [[nodiscard]] std::uint64_t count() const noexcept { return thread_allocation_count() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace supertwist::test
