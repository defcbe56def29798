// Counts heap allocations made by any code (C++ new and C malloc, MuJoCo included) while a
// guard is alive. malloc/calloc/realloc and operator new are replaced in the test program,
// forwarding to glibc's own allocator.
#pragma once

#include <cstddef>

namespace proprio::test {

/// Number of allocations since the last reset while counting was on.
std::size_t allocationCount();

/// Whether the counter sees an allocation made now (else a count of zero would prove nothing).
bool counterSeesAllocations();

class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  std::size_t count() const;

 private:
  std::size_t start_;
};

}  // namespace proprio::test
