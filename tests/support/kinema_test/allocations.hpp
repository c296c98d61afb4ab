#pragma once
// Counting heap allocations, for tests of the hot paths that promise none (IK iterations with a
// reused scratch, layer-stack evaluation). Eigen allocates with malloc and the standard library's
// operator new ends in malloc, so the count interposes malloc itself: one translation unit of a
// test binary invokes KINEMA_TEST_COUNT_MALLOC() at namespace scope. Only on glibc without
// sanitizers (which interpose malloc themselves); elsewhere counting is unavailable and the tests
// that need it skip.

#include <cstddef>

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define KINEMA_TEST_CAN_COUNT_MALLOC 1
#else
#define KINEMA_TEST_CAN_COUNT_MALLOC 0
#endif

namespace kinema::test {

/// The allocations made by this thread while a counting scope was open.
struct MallocCounter {
  bool counting = false;
  std::size_t count = 0;
};
inline thread_local MallocCounter malloc_counter;

/// Calls f and returns how many times this thread called malloc meanwhile (0 where counting is
/// unavailable: check KINEMA_TEST_CAN_COUNT_MALLOC).
template <class F>
std::size_t count_mallocs(F&& f) {
  malloc_counter = {true, 0};
  f();
  const std::size_t n = malloc_counter.count;
  malloc_counter = {};
  return n;
}

}  // namespace kinema::test

#if KINEMA_TEST_CAN_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t size);  // NOLINT(readability-identifier-naming)
#define KINEMA_TEST_COUNT_MALLOC()                                                       \
  extern "C" void* malloc(std::size_t size) noexcept {                                   \
    if (::kinema::test::malloc_counter.counting) ++::kinema::test::malloc_counter.count; \
    return __libc_malloc(size);                                                          \
  }
#else
#define KINEMA_TEST_COUNT_MALLOC()
#endif
