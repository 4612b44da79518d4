#include "pipeline/core/hash.h"
#include "pipeline/core/soup.h"

#include <bit>
#include <cstring>

namespace meshprep {

namespace {
// Coordinates are compared bitwise after mapping -0.0 to +0.0, so "the same number" welds and
// NaN never reaches here (readers reject it).
inline std::uint64_t key_bits(double d) {
  if (d == 0.0) d = 0.0;
  return std::bit_cast<std::uint64_t>(d);
}
}  // namespace

std::size_t weld_exact(TriangleSoup& soup) {
  const std::size_t n = soup.vertex_count();
  if (n == 0) return 0;
  // Open-addressing table of vertex ids, power-of-two size, load factor <= 0.5.
  std::size_t cap = 1;
  while (cap < 2 * n) cap <<= 1;
  std::vector<std::uint32_t> table(cap, ~0u);
  std::vector<std::uint32_t> remap(n);
  std::size_t out = 0;
  const double* p = soup.positions.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t x = key_bits(p[3 * i]), y = key_bits(p[3 * i + 1]), z = key_bits(p[3 * i + 2]);
    std::size_t slot = hash_mix64(x * 0x9e3779b97f4a7c15ULL ^ hash_mix64(y) * 31 ^ hash_mix64(z + 0x632be59bd9b4e019ULL)) & (cap - 1);
    for (;;) {
      const std::uint32_t id = table[slot];
      if (id == ~0u) {
        table[slot] = static_cast<std::uint32_t>(out);
        if (out != i) std::memcpy(&soup.positions[3 * out], &p[3 * i], 3 * sizeof(double));
        remap[i] = static_cast<std::uint32_t>(out++);
        break;
      }
      const double* q = &soup.positions[3 * id];
      if (key_bits(q[0]) == x && key_bits(q[1]) == y && key_bits(q[2]) == z) {
        remap[i] = id;
        break;
      }
      slot = (slot + 1) & (cap - 1);
    }
  }
  soup.positions.resize(3 * out);
  for (auto& idx : soup.triangles) idx = remap[idx];
  return n - out;
}

}  // namespace meshprep
