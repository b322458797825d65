// Counts heap allocations made by this process, so tests can prove a hot path allocates nothing.
// Linking tests/support/allocation_counter.cpp replaces the global operator new.
#pragma once

#include <cstddef>

namespace rvs::testing {

/// Number of calls to the global operator new (any form) since the process started.
std::size_t allocation_count();

/// Allocations made while the scope is alive.
class AllocationScope {
 public:
  AllocationScope() : start_(allocation_count()) {}
  std::size_t allocations() const { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

}  // namespace rvs::testing
