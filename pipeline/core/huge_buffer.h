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

// Small buffers come from malloc; large ones are mapped on their own, so their huge-page flag
// never reaches memory that the heap hands out again (a 4 KiB touch there would fault 2 MiB), and
// freeing them returns the memory at once.
struct FreeDeleter {
  std::size_t mapped = 0;  // bytes mapped (0: malloc)
  void operator()(void* p) const {
#if defined(__linux__)
    if (mapped) {
      munmap(p, mapped);
      return;
    }
#endif
    std::free(p);
  }
};
template <class T>
using Buffer = std::unique_ptr<T[], FreeDeleter>;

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

// n elements of T, uninitialised. Throws Error(ResourceLimit) when the allocation fails.
template <class T>
Buffer<T> make_buffer(std::size_t n) {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (n > (std::size_t(1) << 60) / sizeof(T))
    throw Error(ExitCode::ResourceLimit, "memory", "cannot allocate " + std::to_string(n) + " elements");
  const std::size_t bytes = std::max<std::size_t>(n * sizeof(T), 1);
#if defined(__linux__)
  if (bytes >= 2 * kHuge) {
    // Map 2 MiB more than needed, unmap the unaligned head and the tail.
    const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* m = mmap(nullptr, rounded + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) throw Error(ExitCode::ResourceLimit, "memory", "cannot map " + std::to_string(bytes) + " bytes");
    const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(m);
    const std::uintptr_t aligned = (base + kHuge - 1) & ~(std::uintptr_t(kHuge) - 1);
    if (aligned > base) munmap(m, aligned - base);
    if (base + kHuge > aligned) munmap(reinterpret_cast<void*>(aligned + rounded), base + kHuge - aligned);
#if defined(MADV_HUGEPAGE)
    madvise(reinterpret_cast<void*>(aligned), rounded, MADV_HUGEPAGE);  // a hint; failure only costs the small pages
#endif
    return Buffer<T>(reinterpret_cast<T*>(aligned), FreeDeleter{rounded});
  }
#endif
  void* p = std::malloc(bytes);
  if (!p) throw Error(ExitCode::ResourceLimit, "memory", "cannot allocate " + std::to_string(bytes) + " bytes");
  return Buffer<T>(static_cast<T*>(p));
}

}  // namespace meshprep
