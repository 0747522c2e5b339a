#include "support/alloc_counter.hpp"

#include <pthread.h>

#include <atomic>
#include <cstdlib>

// Two ways to count, one per build:
// - a plain build interposes glibc's allocation functions for the whole test process (the
//   dynamic linker resolves these before libc's);
// - under AddressSanitizer, which owns malloc itself, interposing would hand ASan's free()
//   memory it never allocated and crash every test binary at start. There the counter uses
//   the sanitizer allocator's own hook, which sees the same calls.
#if defined(__SANITIZE_ADDRESS__)
#define REMEDI_ALLOC_COUNTER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REMEDI_ALLOC_COUNTER_ASAN 1
#endif
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_count{0};
std::atomic<bool> g_this_thread_only{false};
std::atomic<pthread_t> g_thread{};
inline void note() {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  if (g_this_thread_only.load(std::memory_order_relaxed) &&
      !pthread_equal(pthread_self(), g_thread.load(std::memory_order_relaxed))) {
    return;
  }
  g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#ifdef REMEDI_ALLOC_COUNTER_ASAN

extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void onMalloc(const volatile void*, std::size_t) {
  note();
}
void onFree(const volatile void*) {}
// Installed before main(): the hook is process-wide, like the interposition below.
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(onMalloc, onFree);
}  // namespace

#else

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* ptr, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
}

extern "C" {
void* malloc(size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* ptr, size_t size) {
  note();
  return __libc_realloc(ptr, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
void* memalign(size_t alignment, size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  note();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}

#endif

namespace remedi::test {
AllocationCounter::AllocationCounter(AllocationScope scope) {
#ifdef REMEDI_ALLOC_COUNTER_ASAN
  (void)g_hooks_installed;
#endif
  g_count = 0;
  g_thread = pthread_self();
  g_this_thread_only = scope == AllocationScope::kThisThread;
  g_counting = true;
}
AllocationCounter::~AllocationCounter() {
  g_counting = false;
}
std::size_t AllocationCounter::count() const {
  return g_count.load();
}
}  // namespace remedi::test
