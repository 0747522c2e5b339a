// Counts heap allocations made by this process (malloc, calloc, realloc, aligned allocation
// and therefore operator new and Eigen's allocator) while a guard is alive. The test
// binary interposes glibc's allocation functions; see alloc_counter.cpp.
#pragma once

#include <cstddef>

namespace remedi::test {

/// Whose allocations count: the whole process's, or only those of the thread that made the
/// counter (the tick's side of a component that hands work to a thread of its own; the
/// sanitizers' runtime allocates on such threads for its own bookkeeping).
enum class AllocationScope { kProcess, kThisThread };

class AllocationCounter {
 public:
  /// Starts counting from zero.
  explicit AllocationCounter(AllocationScope scope = AllocationScope::kProcess);
  ~AllocationCounter();  ///< stops counting
  std::size_t count() const;
};

}  // namespace remedi::test
