// Per-cell patches of the Extended Marching Cubes extractor: cube tables, vertex signs from the
// dexels, edge points, face resolution (one rule both cells of a face agree on) and loop tracing.
#include "pipeline/extract/emc/detail.h"

#include <algorithm>
#include <cmath>

namespace meshprep::emc {
namespace {

CubeTables make_tables() {
  CubeTables t{};
  for (int c = 0; c < 8; ++c) t.corner_offset[c] = {c & 1, (c >> 1) & 1, (c >> 2) & 1};
  const auto corner_of = [](int a, int ua, int b, int ub, int cax, int uc) {
    return (ua << a) | (ub << b) | (uc << cax);
  };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int dc = 0; dc < 2; ++dc)
      for (int db = 0; db < 2; ++db) {
        const int e = 4 * a + db + 2 * dc;
        t.edge_corner[e] = {corner_of(a, 0, b, db, c, dc), corner_of(a, 1, b, db, c, dc)};
        t.edge_face[e] = {2 * b + db, 2 * c + dc};
      }
  }
  const auto edge_between = [&](int c0, int c1) {
    for (int e = 0; e < 12; ++e)
      if ((t.edge_corner[e][0] == c0 && t.edge_corner[e][1] == c1) || (t.edge_corner[e][0] == c1 && t.edge_corner[e][1] == c0))
        return e;
    return -1;
  };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      // (e_b, e_c, e_a) is right-handed: (0,0),(1,0),(1,1),(0,1) in (b, c) is counter-clockwise
      // seen from +a; seen from -a it is the reverse.
      static constexpr int up[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      static constexpr int down[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
      const auto& seq = side ? up : down;
      const int f = 2 * a + side;
      for (int k = 0; k < 4; ++k) t.face_corner[f][k] = corner_of(a, side, b, seq[k][0], c, seq[k][1]);
      for (int k = 0; k < 4; ++k) t.face_edge[f][k] = edge_between(t.face_corner[f][k], t.face_corner[f][(k + 1) % 4]);
    }
  }
  return t;
}

// The crossing of the sign-change edge along axis a starting at grid vertex v.
EdgePoint edge_point(const TriDexel& d, const Settings& s, int a, const std::array<int, 3>& v, bool entering) {
  const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
  const auto line = d.line(a, v[b], v[c]);
  const double lo = v[a], hi = v[a] + 1.0;
  auto first = std::lower_bound(line.begin(), line.end(), lo, [](const Crossing& x, double y) { return x.s < y; });
  auto last = std::lower_bound(first, line.end(), hi, [](const Crossing& x, double y) { return x.s < y; });
  EdgePoint ep;
  double t = 0.5;
  if (first != last) {
    // Several crossings (a producer that did not clean its lines): entering takes the first,
    // leaving the last, so the solid grows rather than shrinks.
    const Crossing& x = entering ? *first : *(last - 1);
    t = x.s - lo;
    ep.n = x.normal;
    ep.tag = x.tag;
    // An entering crossing (outside -> inside along +a) has an outward normal pointing to -a.
    if ((entering && ep.n[a] > 0) || (!entering && ep.n[a] < 0)) ep.n = -ep.n;
    const double len = ep.n.norm();
    if (len > 0) ep.n /= len;
    else ep.synthesized = true;
  } else {
    ep.synthesized = true;
  }
  if (ep.synthesized) {
    ep.n = Vec3(0, 0, 0);
    ep.n[a] = entering ? -1 : 1;
  }
  t = std::clamp(t, s.clearance, 1 - s.clearance);
  ep.p = Vec3(0, 0, 0);
  ep.p[a] = t;
  return ep;
}

}  // namespace

const CubeTables& cube() {
  static const CubeTables t = make_tables();
  return t;
}

bool vertex_inside(const TriDexel& d, int i, int j, int k, bool one_axis) {
  const auto& n = d.grid().n;
  if (i <= 0 || j <= 0 || k <= 0 || i >= n[0] - 1 || j >= n[1] - 1 || k >= n[2] - 1) return false;
  if (one_axis) return d.vertex_inside(0, i, j, k);
  const int votes = int(d.vertex_inside(0, i, j, k)) + int(d.vertex_inside(1, i, j, k));
  if (votes != 1) return votes == 2;
  return d.vertex_inside(2, i, j, k);
}

std::uint8_t cell_signs(const TriDexel& d, int i, int j, int k, bool one_axis) {
  std::uint8_t m = 0;
  if (one_axis) {
    // The x lines alone: each of the four lines gives two corners from one search.
    const auto& n = d.grid().n;
    const bool x0 = i > 0 && i < n[0] - 1, x1 = i + 1 > 0 && i + 1 < n[0] - 1;
    for (int q = 0; q < 4; ++q) {
      const int jj = j + (q & 1), kk = k + (q >> 1);
      if (jj <= 0 || kk <= 0 || jj >= n[1] - 1 || kk >= n[2] - 1) continue;
      const auto line = d.line(0, jj, kk);
      const auto lo = std::lower_bound(line.begin(), line.end(), double(i), [](const Crossing& x, double v) { return x.s < v; });
      const auto hi = std::lower_bound(lo, line.end(), double(i + 1), [](const Crossing& x, double v) { return x.s < v; });
      const int c = 2 * q;  // corner (0, q & 1, q >> 1); c + 1 is its +x neighbour
      if (x0 && ((lo - line.begin()) & 1)) m |= std::uint8_t(1u << c);
      if (x1 && ((hi - line.begin()) & 1)) m |= std::uint8_t(2u << c);
    }
    return m;
  }
  for (int c = 0; c < 8; ++c)
    if (vertex_inside(d, i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1), one_axis)) m |= std::uint8_t(1u << c);
  return m;
}

void evaluate_cell(const TriDexel& d, const Settings& s, int i, int j, int k, std::uint8_t signs, CellPatch& patch) {
  const CubeTables& T = cube();
  patch.signs = signs;
  patch.edge_mask = 0;
  patch.synthesized = 0;
  patch.rejected_features = 0;
  patch.loops = 0;
  const auto in = [signs](int c) { return (signs >> c) & 1; };
  for (int e = 0; e < 12; ++e) {
    const int c0 = T.edge_corner[e][0], c1 = T.edge_corner[e][1];
    if (in(c0) == in(c1)) continue;
    patch.edge_mask |= std::uint16_t(1u << e);
    const int a = e / 4;
    const auto& off = T.corner_offset[c0];
    const std::array<int, 3> v{i + off[0], j + off[1], k + off[2]};
    EdgePoint ep = edge_point(d, s, a, v, in(c1) != 0);
    for (int x = 0; x < 3; ++x)
      if (x != a) ep.p[x] = off[x];
    patch.synthesized += ep.synthesized;
    patch.pt[e] = ep;
  }
  if (!patch.edge_mask) return;

  // Face segments, directed from the entry point (corner order out -> in, counter-clockwise seen
  // from outside the cell) to an exit point (in -> out): the inside is on the right, so the
  // loops come out oriented with the outward normal by the right-hand rule.
  std::array<int, 12> next;
  next.fill(-1);
  for (int f = 0; f < 6; ++f) {
    const auto& fc = T.face_corner[f];
    const auto& fe = T.face_edge[f];
    int entries[2], exits[2], ne = 0, nx = 0;
    for (int q = 0; q < 4; ++q) {
      const int u = in(fc[q]), w = in(fc[(q + 1) % 4]);
      if (!u && w) entries[ne++] = q;
      if (u && !w) exits[nx++] = q;
    }
    if (ne == 1) {
      next[fe[entries[0]]] = fe[exits[0]];
    } else if (ne == 2) {
      // Ambiguous face (diagonal corners alike): the asymptotic decider on corner magnitudes
      // estimated from the crossing positions (sum of the distances to the crossings on the
      // corner's two face edges). The same doubles on both sides of the face, so both cells agree.
      double mag[4];
      for (int q = 0; q < 4; ++q) {
        const int eprev = fe[(q + 3) % 4], enext = fe[q];
        const auto& off = T.corner_offset[fc[q]];
        const int ap = eprev / 4, an = enext / 4;
        mag[q] = std::abs(patch.pt[eprev].p[ap] - off[ap]) + std::abs(patch.pt[enext].p[an] - off[an]);
      }
      const int q_in = in(fc[0]) ? 0 : 1;  // the inside corners are q_in and q_in + 2
      const bool connect_inside = mag[q_in] * mag[q_in + 2] > mag[q_in + 1] * mag[(q_in + 3) % 4];
      for (int r = 0; r < 2; ++r) {
        const int q = entries[r];  // edge from corner q (out) to q+1 (in)
        // Separated inside corners: the entry into corner q+1 leaves it at edge q+1. Connected:
        // the entry at edge q cuts off the outside corner q, whose in -> out edge is q-1.
        next[fe[q]] = connect_inside ? fe[(q + 3) % 4] : fe[(q + 1) % 4];
      }
    }
  }
  int pos = 0;
  std::uint16_t left = patch.edge_mask;
  while (left) {
    const int start = __builtin_ctz(left);
    patch.loop_begin[patch.loops] = static_cast<std::uint8_t>(pos);
    int e = start;
    do {
      patch.loop_edge[pos++] = static_cast<std::uint8_t>(e);
      left = std::uint16_t(left & ~(1u << e));
      e = next[e];
    } while (e != start && e >= 0);
    ++patch.loops;
  }
  patch.loop_begin[patch.loops] = static_cast<std::uint8_t>(pos);

  for (int l = 0; l < patch.loops; ++l) {
    patch.kind[l] = LoopKind::Fan;
    patch.apex[l] = 0;
    if (s.features && feature_point(s, patch, l)) continue;
    const int n = patch.loop_size(l);
    const std::uint8_t* le = patch.loop_edge.data() + patch.loop_begin[l];
    if (n <= 3) continue;
    if (n == 4) {
      // Opposite points of a quad lie on four different faces: both diagonals are safe.
      const double d02 = (patch.pt[le[0]].p - patch.pt[le[2]].p).sqrnorm();
      const double d13 = (patch.pt[le[1]].p - patch.pt[le[3]].p).sqrnorm();
      patch.apex[l] = d13 < d02 ? 1 : 0;
      continue;
    }
    if (n == 5) {
      // A fan apex whose diagonals leave the cell faces (a diagonal on a face could also be an
      // edge of the neighbour cell); the one with the shortest diagonals.
      double best = 1e300;
      int best_apex = -1;
      for (int a = 0; a < n; ++a) {
        bool safe = true;
        double len = 0;
        for (int b = 2; b < n - 1 && safe; ++b) {
          const int ea = le[a], eb = le[(a + b) % n];
          const auto& fa = T.edge_face[ea];
          const auto& fb = T.edge_face[eb];
          safe = fa[0] != fb[0] && fa[0] != fb[1] && fa[1] != fb[0] && fa[1] != fb[1];
          len += (patch.pt[ea].p - patch.pt[eb].p).norm();
        }
        if (safe && len < best) best = len, best_apex = a;
      }
      if (best_apex >= 0) {
        patch.apex[l] = static_cast<std::uint8_t>(best_apex);
        continue;
      }
    }
    Vec3 c(0, 0, 0);
    for (int q = 0; q < n; ++q) c += patch.pt[le[q]].p;
    patch.kind[l] = LoopKind::Center;
    patch.extra[l] = c / n;
  }
}

}  // namespace meshprep::emc
