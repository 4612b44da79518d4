// Uninitialised flat arrays for hot stages: large ones are 2 MiB aligned and marked for
// transparent huge pages, because first-touch page faults of 4 KiB pages were a third of a
// CSR build's time on virtual machines (one fault per 4 KiB; with huge pages one per 2 MiB).
// The caller fills the array (ideally in the parallel pass that first needs it: no serial
// zero-fill); `T` must be trivially copyable and needs no destructor.
#pragma once

#include "pipeline/core/error.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace meshprep {

namespace detail {
// 2 MiB-aligned, huge-page-marked mappings of `bytes` (a multiple of 2 MiB): a retained one when
// one is free (huge_buffer.cpp), else a fresh one; nullptr when the kernel refuses.
void* map_huge(std::size_t bytes);
void unmap_huge(void* p, std::size_t bytes);
}  // namespace detail

// Small buffers come from malloc; large ones are mapped on their own, so their huge-page flag
// never reaches memory that the heap hands out again (a 4 KiB touch there would fault 2 MiB).
// A freed mapping is retained for the next large buffer of the process, up to a limit (see
// set_buffer_retention_limit), and returned to the kernel beyond it.
struct FreeDeleter {
  std::size_t mapped = 0;  // bytes mapped (0: malloc)
  void operator()(void* p) const {
    if (mapped) return detail::unmap_huge(p, mapped);
    std::free(p);
  }
};
template <class T>
using Buffer = std::unique_ptr<T[], FreeDeleter>;

// Retention of freed large buffers. On this project's virtual machines the kernel's first touch
// of fresh memory (fault and zeroing, even on huge pages) costs about 0.3 ms per MiB, as much as
// a stage's own work when a stage runs twice in a job (curvature in `features` and again in
// `remesh`) or a loop maps the same sizes again: a retained mapping is reused as it is (the
// contents are garbage, as for any Buffer) and costs nothing to touch. Retained memory is
// marked MADV_FREE, so the kernel may take it back under memory pressure (then it faults like
// fresh memory); a failed mapping or allocation releases it all first (std::new_handler too).
struct BufferRetention {
  std::size_t limit_bytes = 0;     // largest total retained
  std::size_t retained_bytes = 0;  // free mappings held now
  std::size_t reused = 0;          // buffers served from retained mappings
  std::size_t mapped = 0;          // buffers that needed a fresh mapping
};
BufferRetention buffer_retention();
// The memory a job may count on: physical memory, and at most RLIMIT_AS when one is set (the
// batch's --memory-limit-mb). Stages that can tell their peak from their parameters refuse
// beyond it before allocating.
std::size_t memory_available_bytes();
// Default: an eighth of physical memory, at most 4 GiB, and at most an eighth of RLIMIT_AS when
// one is set. 0 stops retaining and releases what is held.
void set_buffer_retention_limit(std::size_t bytes);

// Marks the whole 2 MiB pages inside [p, p + bytes) for transparent huge pages: for memory that
// another container allocated (reserved) but has not touched yet. A hint; no effect below 4 MiB.
inline void hint_huge_pages([[maybe_unused]] const void* p, [[maybe_unused]] std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const std::uintptr_t b = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (bytes >= 2 * kHuge && e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#endif
}

// n elements of T, uninitialised; 2 MiB and more are mapped (a 4 MB array on fresh 4 KiB pages
// cost ~12 ms of faults here, on huge pages ~1 ms). Throws Error(ResourceLimit) when the
// allocation fails.
template <class T>
Buffer<T> make_buffer(std::size_t n) {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (n > (std::size_t(1) << 60) / sizeof(T))
    throw Error(ExitCode::ResourceLimit, "memory", "cannot allocate " + std::to_string(n) + " elements");
  const std::size_t bytes = std::max<std::size_t>(n * sizeof(T), 1);
  if (bytes >= kHuge) {
    const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* m = detail::map_huge(rounded);
    if (!m) throw Error(ExitCode::ResourceLimit, "memory", "cannot map " + std::to_string(bytes) + " bytes");
    return Buffer<T>(static_cast<T*>(m), FreeDeleter{rounded});
  }
  void* p = std::malloc(bytes);
  if (!p) throw Error(ExitCode::ResourceLimit, "memory", "cannot allocate " + std::to_string(bytes) + " bytes");
  return Buffer<T>(static_cast<T*>(p));
}

}  // namespace meshprep
