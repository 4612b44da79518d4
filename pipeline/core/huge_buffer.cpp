// The retained mappings behind make_buffer (huge_buffer.h): one process-wide free list of
// 2 MiB-aligned ranges, sorted and coalesced by address, served best fit (the unused tail of a
// larger range stays free). Large buffers are few per stage, so one mutex and a fixed list of
// kMaxRanges are enough; nothing allocates under the mutex (the new_handler takes it).
#include "pipeline/core/huge_buffer.h"

#include <array>
#include <mutex>
#include <new>

#include <unistd.h>
#if defined(__linux__)
#include <sys/resource.h>
#endif

namespace meshprep {

namespace {

constexpr std::size_t kHuge = std::size_t{2} << 20;
constexpr std::size_t kMaxRanges = 64;  // free ranges held; a range beyond them is unmapped

std::size_t default_limit() { return std::min(memory_available_bytes() / 8, std::size_t{4} << 30); }

void unmap_now(void* p, std::size_t bytes) {
#if defined(__linux__)
  munmap(p, bytes);
#else
  (void)bytes;
  std::free(p);
#endif
}

struct Range {
  std::uintptr_t at = 0;
  std::size_t size = 0;
};

class Retained {
 public:
  // A free range of exactly `bytes` (cut from the smallest one that holds it), or nullptr.
  void* take(std::size_t bytes) {
    std::lock_guard lock(mutex_);
    std::size_t best = count_;
    for (std::size_t i = 0; i < count_; ++i)
      if (free_[i].size >= bytes && (best == count_ || free_[i].size < free_[best].size)) best = i;
    if (best == count_) {
      ++stats_.mapped;
      return nullptr;
    }
    const std::uintptr_t at = free_[best].at;
    if (free_[best].size > bytes) free_[best] = {at + bytes, free_[best].size - bytes};
    else erase(best);
    stats_.retained_bytes -= bytes;
    ++stats_.reused;
    return reinterpret_cast<void*>(at);
  }

  // Keeps [p, p + bytes) when it fits under the limit, else unmaps it.
  void give(void* p, std::size_t bytes) {
    if (keep(reinterpret_cast<std::uintptr_t>(p), bytes)) return;
    unmap_now(p, bytes);
  }

  // Unmaps every free range; true when there was one.
  bool release() {
    std::array<Range, kMaxRanges> ranges;
    std::size_t n = 0;
    {
      std::lock_guard lock(mutex_);
      ranges = free_;
      n = count_;
      count_ = 0;
      stats_.retained_bytes = 0;
    }
    for (std::size_t i = 0; i < n; ++i) unmap_now(reinterpret_cast<void*>(ranges[i].at), ranges[i].size);
    return n > 0;
  }

  void set_limit(std::size_t bytes) {
    {
      std::lock_guard lock(mutex_);
      stats_.limit_bytes = bytes;
    }
    release();
  }

  BufferRetention stats() {
    std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  bool keep(std::uintptr_t at, std::size_t bytes) {
    std::lock_guard lock(mutex_);
    if (stats_.retained_bytes + bytes > stats_.limit_bytes) return false;
    std::size_t i = 0;  // first range above `at`
    while (i < count_ && free_[i].at < at) ++i;
    const bool join_prev = i > 0 && free_[i - 1].at + free_[i - 1].size == at;
    const bool join_next = i < count_ && at + bytes == free_[i].at;
    if (!join_prev && !join_next && count_ == kMaxRanges) return false;
#if defined(__linux__) && defined(MADV_FREE)
    madvise(reinterpret_cast<void*>(at), bytes, MADV_FREE);
#endif
    if (join_prev && join_next) {
      free_[i - 1].size += bytes + free_[i].size;
      erase(i);
    } else if (join_prev) {
      free_[i - 1].size += bytes;
    } else if (join_next) {
      free_[i] = {at, bytes + free_[i].size};
    } else {
      for (std::size_t k = count_; k > i; --k) free_[k] = free_[k - 1];
      free_[i] = {at, bytes};
      ++count_;
    }
    stats_.retained_bytes += bytes;
    install_new_handler();
    return true;
  }

  void erase(std::size_t i) {
    for (std::size_t k = i + 1; k < count_; ++k) free_[k - 1] = free_[k];
    --count_;
  }

  // Memory held here must not make an allocation elsewhere fail (RLIMIT_AS counts it): the
  // first time something is retained, a new_handler that releases it is put in front of the
  // one in place.
  void install_new_handler() {
    if (handler_installed_) return;
    handler_installed_ = true;
    previous_handler_ = std::set_new_handler(&Retained::on_allocation_failure);
  }
  static void on_allocation_failure();

  std::mutex mutex_;
  std::array<Range, kMaxRanges> free_{};
  std::size_t count_ = 0;
  BufferRetention stats_{default_limit(), 0, 0, 0};
  bool handler_installed_ = false;
  std::new_handler previous_handler_ = nullptr;
};

// Never destroyed: buffers freed during static destruction still find it.
Retained& retained() {
  static Retained* r = new Retained;
  return *r;
}

void Retained::on_allocation_failure() {
  Retained& r = retained();
  if (r.release()) return;  // operator new retries
  if (r.previous_handler_) return r.previous_handler_();
  throw std::bad_alloc();
}

void* map_fresh(std::size_t bytes) {
#if defined(__linux__)
  // Map 2 MiB more than needed, unmap the unaligned head and the tail.
  void* m = mmap(nullptr, bytes + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) return nullptr;
  const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(m);
  const std::uintptr_t aligned = (base + kHuge - 1) & ~(std::uintptr_t(kHuge) - 1);
  if (aligned > base) munmap(m, aligned - base);
  if (base + kHuge > aligned) munmap(reinterpret_cast<void*>(aligned + bytes), base + kHuge - aligned);
#if defined(MADV_HUGEPAGE)
  madvise(reinterpret_cast<void*>(aligned), bytes, MADV_HUGEPAGE);  // a hint; failure only costs the small pages
#endif
  return reinterpret_cast<void*>(aligned);
#else
  return std::aligned_alloc(kHuge, bytes);
#endif
}

}  // namespace

namespace detail {

void* map_huge(std::size_t bytes) {
  if (void* p = retained().take(bytes)) return p;
  if (void* p = map_fresh(bytes)) return p;
  return retained().release() ? map_fresh(bytes) : nullptr;
}

void unmap_huge(void* p, std::size_t bytes) { retained().give(p, bytes); }

}  // namespace detail

BufferRetention buffer_retention() { return retained().stats(); }
void set_buffer_retention_limit(std::size_t bytes) { retained().set_limit(bytes); }

std::size_t memory_available_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  std::size_t bytes = pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : ~std::size_t{0};
#if defined(__linux__)
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) bytes = std::min(bytes, static_cast<std::size_t>(as.rlim_cur));
#endif
  return bytes;
}

}  // namespace meshprep
