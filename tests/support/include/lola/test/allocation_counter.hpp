// Counting every heap allocation of a test executable, to check that a per-tick call
// allocates nothing. Linking lola_test_allocation_counter replaces malloc, calloc, realloc
// and the aligned allocators (forwarding to glibc's): operator new alone would miss Eigen,
// whose heap memory comes from std::malloc. Link it only into a no-allocation test executable.
#pragma once

namespace lola::test {

/// Counts the heap allocations made during its lifetime (one counter alive at a time).
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  long count() const;
};

/// True if a counter sees both a std::malloc (Eigen's path) and an operator new: the check
/// each no-allocation test runs first, that the replacement is linked into its executable.
bool counter_sees_allocations();

/// Keeps the compiler from eliding an allocation whose memory is otherwise unused.
inline void escape(const void* pointer) {
  asm volatile("" : : "g"(pointer) : "memory");
}

}  // namespace lola::test
