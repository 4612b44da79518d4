// Soup-level passes of the clean stage, all on flat arrays:
// - tolerance weld: hash grid with cell size = tolerance, so every pair closer than the
//   tolerance lies in neighbouring cells (27-cell search, union-find, no O(n^2));
// - duplicate faces: sort by the sorted index triple, keep the first of each group; the cyclic
//   order tells the orientation, so "same triangle, opposite orientation" is counted apart;
// - orientation: breadth-first propagation over edges shared by exactly two faces, flipping the
//   fewer faces per component; closed components are then turned outward by the sign of their
//   volume (divergence theorem). Conflicts (non-orientable) stay as edges walked the same way,
//   which build_mesh cuts.
#include "pipeline/core/hash.h"
#include "pipeline/clean/passes.h"

#include "pipeline/core/error.h"
#include "pipeline/core/mesh_build.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace meshprep::clean_detail {

namespace {

inline std::uint64_t cell_hash(std::int64_t x, std::int64_t y, std::int64_t z) {
  return hash_mix64(static_cast<std::uint64_t>(x) * 0x9e3779b97f4a7c15ULL ^ hash_mix64(static_cast<std::uint64_t>(y)) ^
             hash_mix64(static_cast<std::uint64_t>(z) + 0x632be59bd9b4e019ULL) * 31);
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Open-addressing table from cell hash to a run [begin, end) of the vertices sorted by cell.
struct CellTable {
  std::vector<std::uint64_t> key;
  std::vector<std::uint32_t> begin, end;
  std::size_t mask = 0;
  explicit CellTable(std::size_t cells) {
    std::size_t cap = 16;
    while (cap < 2 * cells) cap <<= 1;
    key.assign(cap, 0);
    begin.assign(cap, 0);
    end.assign(cap, 0);  // end == begin == 0 marks an empty slot (runs are never empty)
    mask = cap - 1;
  }
  void insert(std::uint64_t k, std::uint32_t b, std::uint32_t e) {
    std::size_t s = hash_mix64(k) & mask;
    while (end[s] != 0) s = (s + 1) & mask;
    key[s] = k;
    begin[s] = b;
    end[s] = e;
  }
  bool find(std::uint64_t k, std::uint32_t& b, std::uint32_t& e) const {
    for (std::size_t s = hash_mix64(k) & mask; end[s] != 0; s = (s + 1) & mask)
      if (key[s] == k) {
        b = begin[s];
        e = end[s];
        return true;
      }
    return false;
  }
};

// Apply a vertex remap (old -> representative old index) and compact positions.
std::size_t compact_vertices(TriangleSoup& soup, std::vector<std::uint32_t>& parent) {
  const std::size_t n = soup.vertex_count();
  std::vector<std::uint32_t> index(n);
  std::size_t out = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t r = find_root(parent, i);
    if (r == i) {
      if (out != i) std::copy_n(&soup.positions[3 * i], 3, &soup.positions[3 * out]);
      index[i] = static_cast<std::uint32_t>(out++);
    } else {
      index[i] = index[r];  // r < i: already placed
    }
  }
  soup.positions.resize(3 * out);
  for (auto& t : soup.triangles) t = index[t];
  return n - out;
}

}  // namespace

std::size_t weld_within(TriangleSoup& soup, double tolerance) {
  const std::size_t n = soup.vertex_count();
  if (n < 2 || !(tolerance > 0)) return 0;
  const double inv = 1.0 / tolerance, tol2 = tolerance * tolerance;
  const double* p = soup.positions.data();
  double max_abs = 0;
  for (double c : soup.positions) max_abs = std::max(max_abs, std::abs(c));
  if (!(max_abs * inv < 0x1p60))
    throw Error(ExitCode::InvalidJob, "clean: weld_tolerance",
                "tolerance " + std::to_string(tolerance) + " is too small for coordinates up to " + std::to_string(max_abs));
  std::vector<std::array<std::int64_t, 3>> cell(n);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) cell[i][a] = static_cast<std::int64_t>(std::floor(p[3 * i + a] * inv));
    order[i] = {cell_hash(cell[i][0], cell[i][1], cell[i][2]), i};
  }
  std::sort(order.begin(), order.end());
  std::size_t cells = 0;
  for (std::size_t i = 0; i < n; ++i) cells += (i == 0 || order[i].first != order[i - 1].first);
  CellTable table(cells);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && order[j].first == order[i].first) ++j;
    table.insert(order[i].first, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
    i = j;
  }
  std::vector<std::uint32_t> parent(n);
  for (std::uint32_t i = 0; i < n; ++i) parent[i] = i;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          std::uint32_t b, e;
          if (!table.find(cell_hash(cell[i][0] + dx, cell[i][1] + dy, cell[i][2] + dz), b, e)) continue;
          for (std::uint32_t s = b; s < e; ++s) {
            const std::uint32_t j = order[s].second;
            if (j <= i) continue;
            const double ex = p[3 * j] - p[3 * i], ey = p[3 * j + 1] - p[3 * i + 1], ez = p[3 * j + 2] - p[3 * i + 2];
            if (ex * ex + ey * ey + ez * ez > tol2) continue;
            const std::uint32_t ri = find_root(parent, i), rj = find_root(parent, j);
            if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
          }
        }
  }
  return compact_vertices(soup, parent);
}

std::size_t remove_repeated_vertex_faces(TriangleSoup& soup) {
  const std::size_t m = soup.triangle_count();
  const bool regions = !soup.face_region.empty();
  std::size_t out = 0;
  for (std::size_t t = 0; t < m; ++t) {
    const std::uint32_t a = soup.triangles[3 * t], b = soup.triangles[3 * t + 1], c = soup.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    std::copy_n(&soup.triangles[3 * t], 3, &soup.triangles[3 * out]);
    if (regions) soup.face_region[out] = soup.face_region[t];
    ++out;
  }
  soup.triangles.resize(3 * out);
  if (regions) soup.face_region.resize(out);
  return m - out;
}

DuplicateCounts remove_duplicate_faces(TriangleSoup& soup) {
  struct Key {
    std::uint32_t a, b, c, face;
    bool odd;  // cyclic order is odd relative to the sorted triple
  };
  const std::size_t m = soup.triangle_count();
  std::vector<Key> keys(m);
  for (std::uint32_t t = 0; t < m; ++t) {
    std::uint32_t v[3] = {soup.triangles[3 * t], soup.triangles[3 * t + 1], soup.triangles[3 * t + 2]};
    const int r = v[0] < v[1] ? (v[0] < v[2] ? 0 : 2) : (v[1] < v[2] ? 1 : 2);
    const std::uint32_t x = v[(r + 1) % 3], y = v[(r + 2) % 3];
    keys[t] = {v[r], std::min(x, y), std::max(x, y), t, x > y};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& l, const Key& r) {
    if (l.a != r.a) return l.a < r.a;
    if (l.b != r.b) return l.b < r.b;
    if (l.c != r.c) return l.c < r.c;
    return l.face < r.face;
  });
  DuplicateCounts counts;
  std::vector<std::uint8_t> drop(m, 0);
  for (std::size_t i = 0; i < m;) {
    std::size_t j = i + 1;
    for (; j < m && keys[j].a == keys[i].a && keys[j].b == keys[i].b && keys[j].c == keys[i].c; ++j) {
      drop[keys[j].face] = 1;
      ++counts.removed;
      counts.opposite += keys[j].odd != keys[i].odd;
    }
    i = j;
  }
  if (counts.removed == 0) return counts;
  const bool regions = !soup.face_region.empty();
  std::size_t out = 0;
  for (std::size_t t = 0; t < m; ++t) {
    if (drop[t]) continue;
    std::copy_n(&soup.triangles[3 * t], 3, &soup.triangles[3 * out]);
    if (regions) soup.face_region[out] = soup.face_region[t];
    ++out;
  }
  soup.triangles.resize(3 * out);
  if (regions) soup.face_region.resize(out);
  return counts;
}

namespace {

// Six times the signed volume enclosed by the faces of one component, taking `flip` into
// account; points are taken relative to one of them to limit cancellation.
double signed_volume6(const TriangleSoup& soup, const std::vector<std::uint32_t>& faces,
                      const std::vector<std::uint8_t>& flip) {
  const double* p = soup.positions.data();
  const std::uint32_t* tri = soup.triangles.data();
  const double* o = &p[3 * tri[3 * faces[0]]];
  double sum = 0;
  for (std::uint32_t t : faces) {
    const double* a = &p[3 * tri[3 * t]];
    const double* b = &p[3 * tri[3 * t + 1]];
    const double* c = &p[3 * tri[3 * t + 2]];
    const double ax = a[0] - o[0], ay = a[1] - o[1], az = a[2] - o[2];
    const double bx = b[0] - o[0], by = b[1] - o[1], bz = b[2] - o[2];
    const double cx = c[0] - o[0], cy = c[1] - o[1], cz = c[2] - o[2];
    const double det = ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
    sum += flip[t] ? -det : det;
  }
  return sum;
}

}  // namespace

OrientCounts orient_faces(TriangleSoup& soup) {
  const EdgeMates em = pair_edges(soup);
  const std::size_t m = soup.triangle_count();
  std::uint32_t* tri = soup.triangles.data();
  std::vector<std::uint8_t> flip(m, 0), seen(m, 0);
  std::vector<std::uint32_t> comp;  // faces of the current component, in BFS order (also the queue)
  OrientCounts counts;
  for (std::uint32_t seed = 0; seed < m; ++seed) {
    if (seen[seed] || !em.valid[seed]) continue;
    comp.clear();
    comp.push_back(seed);
    seen[seed] = 1;
    bool closed = true;
    std::size_t conflicts = 0;
    for (std::size_t q = 0; q < comp.size(); ++q) {
      const std::uint32_t t = comp[q];
      for (std::uint32_t h = 3 * t; h < 3 * t + 3; ++h) {
        const std::uint32_t g = em.mate[h];
        if (g == kNoMate) {
          closed = false;
          continue;
        }
        const std::uint32_t u = g / 3;
        // Two faces agree when they walk the shared edge in opposite directions.
        const std::uint8_t want = flip[t] ^ static_cast<std::uint8_t>(tri[g] == tri[h]);
        if (!seen[u]) {
          seen[u] = 1;
          flip[u] = want;
          comp.push_back(u);
        } else if (flip[u] != want && h < g) {
          ++conflicts;
        }
      }
    }
    std::size_t flipped = 0;
    for (std::uint32_t t : comp) flipped += flip[t];
    const bool invert_minority = 2 * flipped > comp.size();
    const bool invert_outward = closed && conflicts == 0 &&
                                (signed_volume6(soup, comp, flip) < 0) != invert_minority;
    if (invert_outward) ++counts.components_flipped;
    if (invert_minority != invert_outward)
      for (std::uint32_t t : comp) flip[t] ^= 1;
    counts.conflicts += conflicts;
  }
  for (std::size_t t = 0; t < m; ++t)
    if (flip[t]) {
      std::swap(tri[3 * t + 1], tri[3 * t + 2]);
      ++counts.faces_reoriented;
    }
  return counts;
}

}  // namespace meshprep::clean_detail
