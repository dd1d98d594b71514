// Counts C heap allocations (malloc, calloc, realloc) per thread by interposing glibc's functions in
// the test executable: shared libraries (libddsc, libstdc++) resolve malloc to these. They forward to
// glibc's own implementation, so the allocator is unchanged. This measures what C++ operator new
// counting cannot see: allocations inside Cyclone DDS (serdata, sample buffers) on the ticking thread.
#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

namespace {
thread_local long t_malloc_calls = 0;
std::atomic<long> g_malloc_calls{0};
void count() {
  ++t_malloc_calls;
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

/// malloc/calloc/realloc calls of the calling thread so far (operator new's included).
long malloc_calls_on_this_thread() { return t_malloc_calls; }
/// The same for the whole process (every thread: Cyclone's receive threads included).
long malloc_calls() { return g_malloc_calls.load(std::memory_order_relaxed); }

extern "C" {
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
