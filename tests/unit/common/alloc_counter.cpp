// Replaces the global operator new/delete of the test binary to count allocations (kept in its own
// translation unit so the compiler cannot pair inlined new/free calls and warn).
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_new_calls{0};
// Per thread as well, so a test can tell the allocations of the thread it measures (a node's tick)
// from those of the threads around it (a CSV writer, the DDS layer's listeners).
thread_local long t_new_calls = 0;
}  // namespace

/// operator new calls of the whole process so far.
long operator_new_calls() { return g_new_calls.load(std::memory_order_relaxed); }
/// operator new calls of the calling thread so far.
long operator_new_calls_on_this_thread() { return t_new_calls; }

void* operator new(std::size_t n) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  ++t_new_calls;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
