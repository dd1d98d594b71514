// runtime/process_memory: which loaded files prefault_loop_code() populates, and that the figures and
// page-fault counts loop.json reports come from this process (not from a DDS run: no DDS here).
#include "runtime/process_memory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace teleop::runtime {
namespace {

TEST(ProcessMemory, TheLoopPathIsOwnCodeAndLibmNotTheRestOfTheSystem) {
  // Outside the system's folders: the framework, its build tree, a lab's plugin.
  EXPECT_TRUE(runs_on_the_loop_path("/work/build/lib/libteleop_control.so"));
  EXPECT_TRUE(runs_on_the_loop_path("/usr/local/lib/libteleop_runtime.so"));
  EXPECT_TRUE(runs_on_the_loop_path("/opt/lab/plugins/my_law.so"));
  // libm's code and tables: hardly touched before the first tick.
  EXPECT_TRUE(runs_on_the_loop_path("/usr/lib/x86_64-linux-gnu/libm.so.6"));
  EXPECT_TRUE(runs_on_the_loop_path("/lib/x86_64-linux-gnu/libm.so.6"));
  // The rest of the system: mapped by start-up already, or never run by the loop.
  for (const char* file : {"/usr/lib/x86_64-linux-gnu/libc.so.6", "/usr/lib/x86_64-linux-gnu/libstdc++.so.6.0.30",
                           "/lib/x86_64-linux-gnu/libddsc.so.0debian", "/usr/lib/x86_64-linux-gnu/libcrypto.so.3",
                           "/usr/lib64/ld-linux-x86-64.so.2", "/usr/lib/x86_64-linux-gnu/libmpfr.so.6"})
    EXPECT_FALSE(runs_on_the_loop_path(file)) << file;
}

TEST(ProcessMemory, TheFunctionsOurCodeImportsAreFoundInTheirLibrary) {
  // This test program is our code (outside the system's folders) and calls libm's exp through its
  // GOT: the address exp resolved to lies in libm, and touching the imports into a range around it
  // finds at least that one. A range no pointer reaches finds none.
  volatile double x = 0.5;
  EXPECT_GT(std::exp(x), 1.0);
  double (*const exp_fn)(double) = &::exp;
  const auto at = reinterpret_cast<uintptr_t>(exp_fn);
  EXPECT_GE(touch_imports_into(at, at + 1), 1u);
  const std::vector<char> fresh(4096);  // readable, and no pointer of a GOT leads into the heap
  const auto heap = reinterpret_cast<uintptr_t>(fresh.data());
  EXPECT_EQ(touch_imports_into(heap, heap + fresh.size()), 0u);
}

TEST(ProcessMemory, FiguresAreThisProcesssAndAReserveIsResident) {
  const MemoryFigures before = read_memory_figures();
  ASSERT_GT(before.resident_kib, 0);
  EXPECT_GE(before.peak_resident_kib, before.resident_kib);
  EXPECT_GE(before.heap_kib, 0);
  constexpr std::size_t kBytes = 4 * 1024 * 1024;
  std::vector<char> touched(kBytes, 1);  // 4 MiB written: resident now
  const MemoryFigures after = read_memory_figures();
  EXPECT_GE(after.peak_resident_kib, before.resident_kib + static_cast<int64_t>(kBytes / 1024) * 3 / 4)
      << "VmHWM did not see 4 MiB just written";
  EXPECT_GE(touched.back(), 1);
}

TEST(ProcessMemory, TouchingFreshPagesCountsThisThreadsFaults) {
  const PageFaults before = thread_page_faults();
  prefault_stack(64 * 1024);
  prefault_heap(2 * 1024 * 1024);  // fresh heap: its first touch faults
  const PageFaults after = thread_page_faults();
  EXPECT_GE(after.minor, before.minor);
  EXPECT_GE(after.major, before.major);
  EXPECT_GT(after.minor + after.major, before.minor + before.major) << "2 MiB of fresh heap touched without a fault";
}

}  // namespace
}  // namespace teleop::runtime
