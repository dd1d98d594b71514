#include "runtime/process_memory.hpp"

#include <alloca.h>
#include <link.h>
#include <malloc.h>
#include <pthread.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string_view>

namespace teleop::runtime {

namespace {
std::size_t page_size() { return static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)); }

std::size_t round_up_to_page(std::size_t bytes) {
  const std::size_t page = page_size();
  return (bytes + page - 1) / page * page;
}

std::string set_default_thread_stack(std::size_t bytes) {
  pthread_attr_t attr;
  if (int e = pthread_getattr_default_np(&attr); e != 0) return std::string("pthread_getattr_default_np: ") + std::strerror(e);
  int e = pthread_attr_setstacksize(&attr, round_up_to_page(bytes));
  if (e == 0) e = pthread_setattr_default_np(&attr);
  pthread_attr_destroy(&attr);
  return e == 0 ? std::string() : "thread stack of " + std::to_string(bytes) + " bytes: " + std::strerror(e);
}
}  // namespace

MemorySetup prepare_process_memory(const MemoryPlan& plan) {
  MemorySetup setup;
  // One arena: each further one reserves 64 MiB of address space, all of it locked by mlockall.
  mallopt(M_ARENA_MAX, 1);
  // Never give freed memory back, never serve a block by mmap: a block the loop frees stays
  // resident for its next allocation.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  setup.stack_problem = set_default_thread_stack(plan.thread_stack_bytes);
  if (plan.lock) {
    setup.locked = ::mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0;
    if (!setup.locked) setup.lock_problem = std::string("mlockall: ") + std::strerror(errno);
  }
  return setup;
}

void prefault_for_loop(const MemoryPlan& plan) {
  prefault_stack(plan.loop_stack_bytes);
  prefault_heap(plan.heap_reserve_bytes);
  prefault_loop_code();
}

bool is_system_library(const std::string& file) {
  static constexpr const char* kSystemDirs[] = {"/usr/lib/", "/lib/", "/usr/lib64/", "/lib64/"};
  for (const char* dir : kSystemDirs)
    if (file.rfind(dir, 0) == 0) return true;
  return false;
}

bool runs_on_the_loop_path(const std::string& file) {
  // The framework's and a lab's own code (the services, their libraries, plugins) lies outside the
  // system's library folders. Of the system's, only libm: its code and tables (sin, cos, exp) are
  // hardly touched before the first tick. The pages of libc, libstdc++ and Cyclone that the loop
  // runs are mapped by start-up already (the kernel maps 64 KiB around each fault): populating them
  // whole made a service ~230 KiB larger and left its loop's page faults as they were (0-2 in 10 s).
  if (!is_system_library(file)) return true;
  const std::string name = file.substr(file.rfind('/') + 1);
  return name.rfind("libm.so", 0) == 0;
}

std::size_t touch_imports_into(uintptr_t start, uintptr_t end) {
  struct Search {
    uintptr_t start, end;
    std::size_t touched = 0;
  } search{start, end};
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) -> int {
        auto& s = *static_cast<Search*>(data);
        // The main program has an empty name; the system's libraries are not ours.
        if (info->dlpi_name != nullptr && info->dlpi_name[0] != 0 && is_system_library(info->dlpi_name)) return 0;
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_GNU_RELRO) continue;
          const auto* word = reinterpret_cast<const uintptr_t*>(info->dlpi_addr + ph.p_vaddr);
          for (std::size_t k = 0; k < ph.p_memsz / sizeof(uintptr_t); ++k) {
            if (word[k] < s.start || word[k] >= s.end) continue;
            (void)*reinterpret_cast<const volatile char*>(word[k]);
            ++s.touched;
          }
        }
        return 0;
      },
      &search);
  return search.touched;
}

void prefault_loop_code() {
#ifndef MADV_POPULATE_READ
  constexpr int MADV_POPULATE_READ = 22;  // Linux 5.14
  constexpr int MADV_POPULATE_WRITE = 23;
#endif
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    // "start-end perms offset dev inode path"
    unsigned long start = 0, end = 0;
    char perms[5] = {};
    int path_at = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx %4s %*s %*s %*s %n", &start, &end, perms, &path_at) < 3) continue;
    if (perms[0] != 'r' || path_at <= 0 || line.size() <= static_cast<std::size_t>(path_at)) continue;
    const std::string file = line.substr(static_cast<std::size_t>(path_at));
    if (file.empty() || file[0] != '/' || !runs_on_the_loop_path(file)) continue;
    // Code, and libm's read-only tables (sin, cos, exp). Other read-only mappings are mostly unwind
    // tables (read when an exception is thrown) and the dynamic loader's, already resident; a
    // writable private mapping (.data) is populated for writing, or its first store would still
    // fault (copy on write).
    const bool code = perms[2] == 'x';
    const std::string name = file.substr(file.rfind('/') + 1);
    const bool libm = name.rfind("libm.so", 0) == 0;
    if (!code && perms[1] != 'w' && !libm) continue;
    if (code && libm) {
      // Of libm's code (~460 KiB, every variant of every function) only what our code calls: the
      // same loop faults as populating it whole (2-3 in a seed002 run), ~100-180 KiB less resident.
      touch_imports_into(start, end);
      continue;
    }
    const int advice = perms[1] == 'w' ? MADV_POPULATE_WRITE : MADV_POPULATE_READ;
    ::madvise(reinterpret_cast<void*>(start), end - start, advice);  // best effort: older kernels refuse
  }
}

[[gnu::noinline]] void prefault_stack(std::size_t bytes) {
  if (bytes == 0) return;
  auto* stack = static_cast<volatile char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += page_size()) stack[i] = 0;
  stack[bytes - 1] = 0;
}

void prefault_heap(std::size_t bytes) {
  if (bytes == 0) return;
  auto* heap = static_cast<volatile char*>(std::malloc(bytes));
  if (heap == nullptr) return;
  for (std::size_t i = 0; i < bytes; i += page_size()) heap[i] = 0;
  std::free(const_cast<char*>(heap));
}

MemoryFigures read_memory_figures() {
  MemoryFigures f;
  std::ifstream status("/proc/self/status");
  std::string line;
  const auto field = [&](std::string_view key, int64_t& out) {
    if (line.compare(0, key.size(), key) == 0) out = std::strtoll(line.c_str() + key.size(), nullptr, 10);
  };
  while (std::getline(status, line)) {
    field("VmRSS:", f.resident_kib);
    field("VmHWM:", f.peak_resident_kib);
    field("VmLck:", f.locked_kib);
  }
  const struct mallinfo2 m = mallinfo2();
  f.heap_kib = static_cast<int64_t>((m.arena + m.hblkhd) / 1024);
  return f;
}

PageFaults thread_page_faults() {
  rusage u{};
  if (::getrusage(RUSAGE_THREAD, &u) != 0) return {};
  return {u.ru_minflt, u.ru_majflt};
}

}  // namespace teleop::runtime
