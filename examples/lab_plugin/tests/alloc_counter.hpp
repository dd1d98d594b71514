#pragma once
// Counts the test executable's heap allocations (alloc_counter.cpp replaces the global operator
// new), so that a test can assert that a 1 kHz path (a device step, a law's compute) allocates
// nothing. The idea of the framework's tests/unit/common/alloc_counter.cpp, written again here: a
// lab's project cannot link the framework's tests.
namespace lab::test {

/// operator new calls of the whole process so far.
long heap_allocations();

}  // namespace lab::test
