#pragma once
/// How a service process holds its memory (docs/time.md, "Memory"). No DDS here: the Cyclone side
/// (its threads' stacks and receive buffers, in its configuration) is dds::use_service_sizing().
///
/// By default glibc gives every thread an 8 MiB stack and every thread that allocates its own
/// 64 MiB malloc arena, and mlockall(MCL_CURRENT | MCL_FUTURE) makes all of it resident: a service of
/// nine threads then held ~85 MiB resident and ~410 MiB locked. prepare_process_memory() instead, before
/// any thread exists:
///  - sizes every thread's stack created afterwards (ours and Cyclone's) to `thread_stack_bytes`;
///  - keeps one malloc arena that never shrinks and never maps a block of its own, so a block
///    freed on the loop path is reused, not given back and faulted in again;
///  - with `lock`, locks the pages the process touches as it touches them (MCL_ONFAULT), after
///    touching on purpose what the loop path will use: the loop thread's stack, a heap reserve and
///    the code of the libraries the loop runs. loop.json's page-fault counts of the loop thread show
///    what, if anything, is still faulted in during the run.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace teleop::runtime {

/// What a service reserves and locks before its loop starts.
struct MemoryPlan {
  /// Stack of every thread created after prepare_process_memory() [bytes]; services.<s>.thread_stack_kib.
  std::size_t thread_stack_bytes = 256 * 1024;
  /// Stack of the calling (loop) thread touched before the loop [bytes].
  std::size_t loop_stack_bytes = 128 * 1024;
  /// Heap touched and handed back to malloc before the loop, so that allocations during the run
  /// (Cyclone's, per write and per received message, on its threads too: one arena) find resident
  /// memory [bytes]. A real-time seed002 service's loop thread then takes 0-3 page faults in 10 s
  /// (loop.json memory); with 128 KiB up to 6, with none up to 32. (It was 1 MiB while the loop's
  /// timing statistics wrote 800 KiB of histograms at its start: runtime/loop_stats.hpp.)
  std::size_t heap_reserve_bytes = 256 * 1024;
  /// Lock memory (mlockall with MCL_ONFAULT).
  bool lock = false;
};

/// What prepare_process_memory() achieved.
struct MemorySetup {
  bool locked = false;        ///< mlockall succeeded
  std::string lock_problem;   ///< why it did not ("" if it did or was not asked)
  std::string stack_problem;  ///< why the default thread stack size could not be set ("" if it was)
};

/// Applies `plan` to this process: malloc's settings, the default thread stack, the lock. Call once,
/// before any other thread exists.
MemorySetup prepare_process_memory(const MemoryPlan& plan);

/// Touches the plan's loop stack (of the calling thread) and heap reserve. Call on the loop thread
/// just before the loop, after start-up has taken what it needs from the heap.
void prefault_for_loop(const MemoryPlan& plan);

/// Touches `bytes` of the calling thread's stack below the caller's frame, so that they are resident
/// (and locked, after mlockall) before a loop needs them.
void prefault_stack(std::size_t bytes);

/// Allocates `bytes`, touches every page and frees them again: with trimming off they stay in the
/// heap, resident, for later allocations.
void prefault_heap(std::size_t bytes);

/// Makes the code the loop runs and the data it reads resident (MADV_POPULATE_READ/WRITE of the
/// mappings of every file for which runs_on_the_loop_path() holds; of libm's code only what
/// touch_imports_into() reaches), so that their first use in a tick is not a page fault. (Not the
/// whole heap: freed and never reused blocks in it made a seed002 service 1-3 MiB larger.)
void prefault_loop_code();

/// Reads one byte at every address in [start, end) that a resolved pointer of our own code holds:
/// the GOT entries (in the RELRO segment, bound at start-up: BIND_NOW) of the program and of every
/// loaded object outside the system's library folders. Each read maps the 64 KiB around it (the
/// kernel's fault-around), so the functions our code imports from a library whose range this is
/// are resident without the rest of it. [start, end) must be readable (a mapping of /proc/self/maps).
/// Returns the number of addresses read.
std::size_t touch_imports_into(uintptr_t start, uintptr_t end);

/// Whether the loaded file `file` (an absolute path) holds code a service's loop runs: anything outside
/// the system's library folders (the framework, plugins), and of the system's libm (start-up has
/// already mapped what the loop runs of libc, libstdc++ and Cyclone).
bool runs_on_the_loop_path(const std::string& file);

/// The process's memory now, from /proc/self/status [KiB]; -1 where the kernel does not say.
struct MemoryFigures {
  int64_t resident_kib = -1;       ///< VmRSS
  int64_t peak_resident_kib = -1;  ///< VmHWM
  int64_t locked_kib = -1;         ///< VmLck
  int64_t heap_kib = -1;           ///< bytes malloc holds from the system (mallinfo2 arena + mmap)
};
MemoryFigures read_memory_figures();

/// Page faults of the calling thread so far (getrusage RUSAGE_THREAD).
struct PageFaults {
  int64_t minor = 0;  ///< served without I/O (first touch of a page, a page in the page cache)
  int64_t major = 0;  ///< needed I/O
};
PageFaults thread_page_faults();

}  // namespace teleop::runtime
