// Counts heap allocations made by this process (malloc, calloc, realloc, aligned allocation
// and therefore operator new and Eigen's allocator) while a guard is alive. The test
// binary interposes glibc's allocation functions; see alloc_counter.cpp.
#pragma once

#include <cstddef>

namespace remedi::test {

class AllocationCounter {
 public:
  AllocationCounter();   ///< starts counting from zero
  ~AllocationCounter();  ///< stops counting
  std::size_t count() const;
};

}  // namespace remedi::test
