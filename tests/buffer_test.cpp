// Tests of make_buffer's retained mappings (pipeline/core/huge_buffer.h): reuse, best fit and
// coalescing, the retention limit, and that held memory never makes another allocation fail.
#include "pipeline/core/huge_buffer.h"

#include "pipeline/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/resource.h>
#endif

using namespace meshprep;

namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

// Starts from an empty pool with a known limit.
class BufferRetentionTest : public ::testing::Test {
 protected:
  void SetUp() override { set_buffer_retention_limit(256 * kMiB); }
  void TearDown() override { set_buffer_retention_limit(256 * kMiB); }
};

}  // namespace

TEST_F(BufferRetentionTest, FreedMappingIsReusedWithItsPages) {
  std::uint8_t* first = nullptr;
  {
    Buffer<std::uint8_t> a = make_buffer<std::uint8_t>(8 * kMiB);
    first = a.get();
    for (std::size_t i = 0; i < 8 * kMiB; i += 4096) a[i] = 7;
  }
  const BufferRetention held = buffer_retention();
  EXPECT_EQ(held.retained_bytes, 8 * kMiB);
  Buffer<std::uint8_t> b = make_buffer<std::uint8_t>(8 * kMiB - 100);  // rounds to the same 8 MiB
  EXPECT_EQ(b.get(), first);
  EXPECT_EQ(buffer_retention().reused, held.reused + 1);
  EXPECT_EQ(buffer_retention().retained_bytes, 0u);
  for (std::size_t i = 0; i < 8 * kMiB - 100; i += 4096) b[i] = 1;  // writable
  EXPECT_EQ(b[0], 1);
}

TEST_F(BufferRetentionTest, BestFitSplitsAndNeighboursCoalesce) {
  std::uint8_t* base = nullptr;
  { base = make_buffer<std::uint8_t>(16 * kMiB).get(); }  // freed at once: one 16 MiB range held
  {
    Buffer<std::uint8_t> a = make_buffer<std::uint8_t>(6 * kMiB);
    EXPECT_EQ(a.get(), base);  // cut from the front
    EXPECT_EQ(buffer_retention().retained_bytes, 10 * kMiB);
    Buffer<std::uint8_t> b = make_buffer<std::uint8_t>(10 * kMiB);
    EXPECT_EQ(b.get(), base + 6 * kMiB);  // the tail
    EXPECT_EQ(buffer_retention().retained_bytes, 0u);
  }
  // Both halves back, merged: a 16 MiB request fits again without a new mapping.
  const std::size_t mapped = buffer_retention().mapped;
  Buffer<std::uint8_t> c = make_buffer<std::uint8_t>(16 * kMiB);
  EXPECT_EQ(c.get(), base);
  EXPECT_EQ(buffer_retention().mapped, mapped);
}

TEST_F(BufferRetentionTest, LimitBoundsWhatIsHeld) {
  set_buffer_retention_limit(8 * kMiB);
  { Buffer<double> a = make_buffer<double>(10 * kMiB / sizeof(double)); }
  EXPECT_EQ(buffer_retention().retained_bytes, 0u);  // larger than the limit: returned to the kernel
  { Buffer<double> a = make_buffer<double>(6 * kMiB / sizeof(double)); }
  EXPECT_EQ(buffer_retention().retained_bytes, 6 * kMiB);
  set_buffer_retention_limit(0);  // releases what is held and stops retaining
  EXPECT_EQ(buffer_retention().retained_bytes, 0u);
  { Buffer<double> a = make_buffer<double>(6 * kMiB / sizeof(double)); }
  EXPECT_EQ(buffer_retention().retained_bytes, 0u);
  EXPECT_EQ(buffer_retention().limit_bytes, 0u);
}

// Buffers made and freed on many threads at once never share memory: each task fills its own
// with its index and finds it intact after the others ran.
TEST_F(BufferRetentionTest, ConcurrentBuffersNeverOverlap) {
  std::atomic<int> broken{0};
  parallel_for_each_index(64, [&](std::size_t task) {
    for (int round = 0; round < 4; ++round) {
      const std::size_t n = (2 + (task + round) % 5) * kMiB / sizeof(std::uint32_t);
      Buffer<std::uint32_t> b = make_buffer<std::uint32_t>(n);
      for (std::size_t i = 0; i < n; i += 1024) b[i] = static_cast<std::uint32_t>(task);
      for (std::size_t i = 0; i < n; i += 1024) broken += b[i] != task;
    }
  }, 1);
  EXPECT_EQ(broken.load(), 0);
  EXPECT_LE(buffer_retention().retained_bytes, buffer_retention().limit_bytes);
}

TEST_F(BufferRetentionTest, SmallBuffersAreNotMapped) {
  const BufferRetention before = buffer_retention();
  { Buffer<int> a = make_buffer<int>(1000); }
  EXPECT_EQ(buffer_retention().mapped, before.mapped);
  EXPECT_EQ(buffer_retention().retained_bytes, 0u);
}

#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
// Under an address-space limit (the batch's --memory-limit-mb), memory held for reuse must not
// turn an allocation that fits into an out-of-memory exit: a failing operator new releases it
// and retries. In a child process, with the limit set just above what is mapped plus 400 MiB.
namespace {

[[noreturn]] void allocate_under_address_space_limit() {
  set_buffer_retention_limit(std::size_t{1} << 30);
  { Buffer<std::uint8_t> held = make_buffer<std::uint8_t>(512 * kMiB); }
  if (buffer_retention().retained_bytes != 512 * kMiB) std::_Exit(2);
  unsigned long pages = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f || std::fscanf(f, "%lu", &pages) != 1) std::_Exit(3);
  std::fclose(f);
  const rlimit as{pages * 4096 + 400 * kMiB, RLIM_INFINITY};
  if (setrlimit(RLIMIT_AS, &as) != 0) std::_Exit(4);
  try {
    std::vector<char> big(600 * kMiB, 1);  // fits only once the held 512 MiB are gone
    std::_Exit(big[12345] == 1 && buffer_retention().retained_bytes == 0 ? 0 : 5);
  } catch (const std::bad_alloc&) {
    std::_Exit(6);
  }
}

}  // namespace

TEST_F(BufferRetentionTest, HeldMemoryIsReleasedWhenAnAllocationFails) {
  EXPECT_EXIT(allocate_under_address_space_limit(), ::testing::ExitedWithCode(0), "");
}
#endif
