// The one parallel helper (as manifold's parallel.h): serial below a size threshold, TBB above.
// Hot loops over flat arrays go through here so grain size and the serial cut-off live in one place;
// no other file of pipeline/ or io/ includes TBB.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>

namespace meshprep {

inline constexpr std::size_t kSerialBelow = 4096;

// Sorts [first, last) (random access) ascending: std::sort below the threshold, TBB's above.
template <class It>
void parallel_sort(It first, It last) {
  if (static_cast<std::size_t>(last - first) < kSerialBelow) std::sort(first, last);
  else tbb::parallel_sort(first, last);
}

// body(begin, end) over [0, n) in chunks.
template <class Body>
void parallel_for_range(std::size_t n, Body&& body, std::size_t grain = 1024) {
  if (n < kSerialBelow) {
    if (n) body(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

// fn(i) for every i in [0, n).
template <class Fn>
void parallel_for_each_index(std::size_t n, Fn&& fn, std::size_t grain = 1024) {
  parallel_for_range(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) fn(i);
  }, grain);
}

// a() and b(), at the same time when a thread is free: independent work (neither writes what the
// other reads), each of which may use the helpers above.
template <class A, class B>
void parallel_invoke(A&& a, B&& b) {
  tbb::parallel_invoke(a, b);
}

// Reduction: chunk(begin, end) -> T, join(T, T) -> T. Deterministic: the range is split the same
// way whatever the threads do, so floating-point sums come out bit-identical from run to run
// (a report gate at its limit cannot flip between two runs of the same job).
template <class T, class Chunk, class Join>
T parallel_reduce_range(std::size_t n, T identity, Chunk&& chunk, Join&& join, std::size_t grain = 1024) {
  if (n < kSerialBelow) return n ? join(identity, chunk(std::size_t{0}, n)) : identity;
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, n, grain), identity,
      [&](const tbb::blocked_range<std::size_t>& r, T acc) { return join(acc, chunk(r.begin(), r.end())); },
      join);
}

// fn(i) for every i in [0, n), where each i is a large piece of work (a slab, a grid row, a
// chunk of a thousand cells): no serial cut-off, and TBB may run every index as its own task
// (grain 1, its default partitioner).
template <class Index, class Fn>
void parallel_for_each_task(Index n, Fn&& fn) {
  tbb::parallel_for(Index(0), n, fn);
}

// The same, calling report(done) on the calling thread after each task that thread ran itself
// (TBB runs tasks on the waiting caller too), `done` counting the tasks all threads finished:
// a loop's progress goes out through the thread that owns the Context, for one relaxed atomic
// add a task.
template <class Index, class Fn, class Report>
void parallel_for_each_task(Index n, Fn&& fn, Report&& report) {
  std::atomic<Index> done{0};
  const std::thread::id caller = std::this_thread::get_id();
  tbb::parallel_for(Index(0), n, [&](Index i) {
    fn(i);
    const Index finished = done.fetch_add(1, std::memory_order_relaxed) + 1;
    if (std::this_thread::get_id() == caller) report(finished);
  });
}

// Scratch per worker thread (tbb::enumerable_thread_specific): local() is the calling thread's
// T, default-constructed on its first call and reused by every later chunk that thread runs.
// for_each visits the instances made so far, in no particular order: combine them with an
// order-independent operation (sums, or sort afterwards).
template <class T>
class PerThread {
 public:
  T& local() { return slots_.local(); }
  template <class Fn>
  void for_each(Fn&& fn) {
    for (T& t : slots_) fn(t);
  }
  template <class Fn>
  void for_each(Fn&& fn) const {
    for (const T& t : slots_) fn(t);
  }

 private:
  tbb::enumerable_thread_specific<T> slots_;
};

}  // namespace meshprep
