// The one parallel helper (as manifold's parallel.h): serial below a size threshold, TBB above.
// Hot loops over flat arrays go through here so grain size and the serial cut-off live in one place.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <cstddef>

namespace meshprep {

inline constexpr std::size_t kSerialBelow = 4096;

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

// Reduction: chunk(begin, end) -> T, join(T, T) -> T.
template <class T, class Chunk, class Join>
T parallel_reduce_range(std::size_t n, T identity, Chunk&& chunk, Join&& join, std::size_t grain = 1024) {
  if (n < kSerialBelow) return n ? join(identity, chunk(std::size_t{0}, n)) : identity;
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, grain), identity,
      [&](const tbb::blocked_range<std::size_t>& r, T acc) { return join(acc, chunk(r.begin(), r.end())); },
      join);
}

}  // namespace meshprep
