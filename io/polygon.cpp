// Polygon triangulation by ear clipping (Meisters 1975, "Polygons have ears") in the plane of
// the polygon's Newell normal. Convex polygons come out as a fan; a polygon with no valid ear
// (self-intersecting or degenerate), or too large to clip, falls back to a strip so no face is
// lost.
#include <cmath>

#include "io/detail/formats.h"

namespace meshprep::io {

namespace {
// Beyond this, O(n^2) ear clipping could stall on a hostile file; a strip is used instead.
constexpr std::size_t kMaxEarClipCorners = 256;

// Corners taken alternately from both ends (0 1 n-1, 1 n-2 n-1, 1 2 n-2, ...): on a convex
// polygon every triangle spans one slab of it, so each touches only its neighbours' bounding
// boxes. A fan's triangles all meet at one corner, and every pair of their boxes overlaps, which
// made the self-intersection search quadratic (a 32,768-corner face: 39 s).
void strip(const std::uint32_t* ids, std::size_t n, std::vector<std::uint32_t>& out) {
  std::size_t lo = 0, hi = n - 1;
  for (bool from_lo = true; hi - lo >= 2; from_lo = !from_lo) {
    if (from_lo) out.insert(out.end(), {ids[lo], ids[lo + 1], ids[hi]}), ++lo;
    else out.insert(out.end(), {ids[lo], ids[hi - 1], ids[hi]}), --hi;
  }
}
}  // namespace

void SoupBuilder::triangulate_polygon(const std::vector<double>& positions, const std::uint32_t* ids,
                                      std::size_t n, std::vector<std::uint32_t>& out,
                                      std::vector<std::uint32_t>& scratch) {
  if (n > kMaxEarClipCorners) return strip(ids, n, out);
  // Newell normal, then a 2D frame: drop the dominant axis.
  double nx = 0, ny = 0, nz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double* a = &positions[3 * ids[i]];
    const double* b = &positions[3 * ids[(i + 1) % n]];
    nx += (a[1] - b[1]) * (a[2] + b[2]);
    ny += (a[2] - b[2]) * (a[0] + b[0]);
    nz += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const double ax = std::fabs(nx), ay = std::fabs(ny), az = std::fabs(nz);
  int u = 0, v = 1;
  double sign = nz;
  if (ax >= ay && ax >= az) u = 1, v = 2, sign = nx;
  else if (ay >= az) u = 2, v = 0, sign = ny;
  if (sign == 0) return strip(ids, n, out);
  const double orient = sign > 0 ? 1.0 : -1.0;
  auto P = [&](std::uint32_t id, int k) { return positions[3 * id + static_cast<std::size_t>(k)]; };
  auto cross = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    return orient * ((P(b, u) - P(a, u)) * (P(c, v) - P(a, v)) - (P(b, v) - P(a, v)) * (P(c, u) - P(a, u)));
  };
  scratch.assign(ids, ids + n);
  // The tip index stays put after a clip, so a convex polygon is the fan from corner 0 and costs
  // O(n^2); the work budget bounds hostile input (then the rest is fanned).
  std::size_t i = 1, since_clip = 0;
  std::int64_t budget = 4 * static_cast<std::int64_t>(n) * static_cast<std::int64_t>(n) + 64;
  while (scratch.size() > 3 && since_clip < scratch.size() && budget > 0) {
    const std::size_t m = scratch.size();
    i %= m;
    const std::uint32_t a = scratch[(i + m - 1) % m], b = scratch[i], c = scratch[(i + 1) % m];
    bool ear = cross(a, b, c) > 0;  // not reflex or flat
    for (std::size_t j = 0; j < m && ear; ++j, --budget) {
      const std::uint32_t q = scratch[j];
      if (q == a || q == b || q == c) continue;
      ear = !(cross(a, b, q) >= 0 && cross(b, c, q) >= 0 && cross(c, a, q) >= 0);
    }
    if (!ear) {
      ++i;
      ++since_clip;
      --budget;
      continue;
    }
    out.insert(out.end(), {a, b, c});
    scratch.erase(scratch.begin() + static_cast<std::ptrdiff_t>(i));
    since_clip = 0;
  }
  strip(scratch.data(), scratch.size(), out);
}

}  // namespace meshprep::io
