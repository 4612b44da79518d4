// A cheap certificate that a collapse creates no self-intersection with its 2-ring, tried before
// the exact pairwise test of decimate_collapse.cpp (which stays the fallback). Project the new
// fan (the star of the kept vertex at p) and every 2-ring face onto the plane normal to the fan's
// area-weighted normal n. If
//   (1) every new fan face projects with positive orientation (normal within acos(kMinCos) of n)
//   (2) and the projected link winds exactly once around p, the projected fan faces tile the link
//       polygon P once (P is simple and star-shaped around p). Then a 2-ring face G around a link
//       vertex l is cleared when
//   (3) P lies in its corner cone at l (l strictly convex, every link vertex inside the cone),
//   (4) G projects with positive orientation (its normal has a positive n component), and G's
//       corner cone at l and P's have disjoint interiors (a triangle lies in its cone at each of
//       its corners).
// Then the projections of G and of every fan face have disjoint interiors, so in 3D the two
// faces can meet only on their boundaries (the projection is an affine bijection on each face):
// they touch at most. A cleared face across a link edge is not folded onto the fan: the fan
// face's normal has an n component >= kMinCos and G's a positive one, so their dot product stays
// above the exact test's -0.9995 (kMinCos > 0.032). Corners that are not strictly convex, and
// convex corners whose cone misses part of the link, clear G by separating lines instead (the
// lines along the corner's link edges or G's edges, then a 2D separating-axis test per fan face).
// The 2-ring faces not cleared are handed to the exact test; boundary fans and fans failing
// (1)-(2) are left to it entirely. O(k²) arithmetic for a fan of k faces (k ~ 10), no allocation.
// On the test shapes (smooth and crumpled sphere and torus) every edge gets the exact test's
// verdict. Where faces are nearly coplanar the exact test's intersection-line intervals are
// ill-conditioned and report neighbours that only touch as crossing; the certificate clears
// those (fandisk x64: 53 instead of 1733 refusals; the output has 49 self-intersecting face
// pairs by the quality report's global check, as with the exact test alone).
#include "pipeline/decimate/detail.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace meshprep::decimate_detail {

namespace {

constexpr int kMaxFan = 32;        // larger fans go to the exact test
constexpr double kMinCos = 0.05;   // normals within ~87° of the projection direction
constexpr double kAngleEps = 1e-9; // margin of the 2D orientation tests, relative to the fan's size²

struct P2 {
  double x = 0, y = 0;
};
[[gnu::always_inline]] inline P2 operator-(const P2& a, const P2& b) { return {a.x - b.x, a.y - b.y}; }
[[gnu::always_inline]] inline double cross(const P2& a, const P2& b) { return a.x * b.y - a.y * b.x; }
[[gnu::always_inline]] inline double len2(const P2& a) { return a.x * a.x + a.y * a.y; }

// cross(a, b) <= -tol: a robustly clockwise of b (tol = kAngleEps · the fan's squared radius,
// far above the rounding of a cross product of vectors of the 2-ring's size).
[[gnu::always_inline]] inline bool robustly_cw(const P2& a, const P2& b, double tol) { return cross(a, b) <= -tol; }

// Is direction d robustly outside the open cone swept counter-clockwise from s to e (< 180°)?
[[gnu::always_inline]] inline bool outside_cone(const P2& s, const P2& e, const P2& d, double tol) {
  return robustly_cw(s, d, tol) || robustly_cw(d, e, tol);
}

// Does the face with edge vectors ga, gb (3D) and their projections da, db project with positive
// orientation, its normal within acos(kMinCos) of the projection direction?
[[gnu::always_inline]] inline bool projects_upright(const Vec3& ga, const Vec3& gb, const P2& da, const P2& db) {
  const double orient = cross(da, db);
  return orient > 0 && orient * orient >= kMinCos * kMinCos * OpenMesh::cross(ga, gb).sqrnorm();
}

// At reflex link vertex i (neighbours ip, in): does every fan face (p, L[j], L[j+1]) not at i lie
// in the closed inner half-plane of the line along d_next or of the line along d_prev? Q holds
// the link relative to p (p at the origin).
bool far_faces_inside(const std::array<P2, kMaxFan>& Q, std::size_t k, std::size_t i, const P2& d_next,
                      const P2& d_prev) {
  const std::size_t ip = i == 0 ? k - 1 : i - 1;
  const P2 origin{0, 0};
  const P2 dp = origin - Q[i];
  const bool p_next = cross(d_next, dp) >= 0, p_prev = cross(d_prev, dp) <= 0;
  for (std::size_t j = 0; j < k; ++j) {
    if (j == i || j == ip) continue;
    const P2 d0 = Q[j] - Q[i], d1 = Q[j + 1 == k ? 0 : j + 1] - Q[i];
    const bool by_next = p_next && cross(d_next, d0) >= 0 && cross(d_next, d1) >= 0;
    if (!by_next && !(p_prev && cross(d_prev, d0) <= 0 && cross(d_prev, d1) <= 0)) return false;
  }
  return true;
}

// Do two 2D triangles have disjoint interiors? Separating axis test over the six edge normals
// (exact for convex polygons; touching projections count as apart).
bool triangles_apart(const std::array<P2, 3>& g, const std::array<P2, 3>& t) {
  for (int side = 0; side < 2; ++side) {
    const std::array<P2, 3>& e = side == 0 ? g : t;
    for (int k = 0; k < 3; ++k) {
      const P2 d = e[(k + 1) % 3] - e[k];
      const P2 axis{-d.y, d.x};
      double g_lo = INFINITY, g_hi = -INFINITY, t_lo = INFINITY, t_hi = -INFINITY;
      for (int m = 0; m < 3; ++m) {
        const double x = axis.x * g[m].x + axis.y * g[m].y, y = axis.x * t[m].x + axis.y * t[m].y;
        g_lo = std::min(g_lo, x), g_hi = std::max(g_hi, x), t_lo = std::min(t_lo, y), t_hi = std::max(t_hi, y);
      }
      if (g_hi <= t_lo || t_hi <= g_lo) return true;
    }
  }
  return false;
}

// For a 2-ring face G = (l, a, b) at link vertex i whose corner cone misses the two fan faces at
// l: does every other fan face lie on the closed outer side of the line along da (G is on its
// left) or of the line along db (G is on its right), or else apart from G by the separating axis
// test? (Coordinates relative to l.)
bool far_faces_beside(const std::array<P2, kMaxFan>& Q, std::size_t k, std::size_t i, const P2& da, const P2& db) {
  const std::size_t ip = i == 0 ? k - 1 : i - 1;
  const P2 origin{0, 0};
  const P2 dp = origin - Q[i];
  const bool p_a = cross(da, dp) <= 0, p_b = cross(db, dp) >= 0;
  for (std::size_t j = 0; j < k; ++j) {
    if (j == i || j == ip) continue;
    const P2 d0 = Q[j] - Q[i], d1 = Q[j + 1 == k ? 0 : j + 1] - Q[i];
    const bool by_a = p_a && cross(da, d0) <= 0 && cross(da, d1) <= 0;
    if (by_a || (p_b && cross(db, d0) >= 0 && cross(db, d1) >= 0)) continue;
    if (!triangles_apart({P2{0, 0}, da, db}, {dp, d0, d1})) return false;
  }
  return true;
}

}  // namespace

bool fan_embedding_certified(const State& s, Scratch& sc, const Candidate& c) {
  const std::uint32_t u = c.from, v = c.to;
  const std::size_t k = sc.fan.size();
  if (s.boundary[u] || s.boundary[v] || k < 4 || k > std::size_t(kMaxFan)) return false;
  // The new fan's link edges x → y (the fan face (v, x, y) runs counter-clockwise around p).
  std::array<std::uint32_t, kMaxFan> edge_from, edge_to;
  Vec3 nsum(0, 0, 0);
  for (std::size_t i = 0; i < k; ++i) {
    const std::uint32_t* t = &s.tri[3 * sc.fan[i]];
    const int at = t[0] == u || t[0] == v ? 0 : t[1] == u || t[1] == v ? 1 : 2;
    edge_from[i] = t[(at + 1) % 3];
    edge_to[i] = t[(at + 2) % 3];
    nsum += OpenMesh::cross(s.pos[edge_from[i]] - c.p, s.pos[edge_to[i]] - c.p);
  }
  // The link as one cycle L[0..k): the edges chained from edge 0; any other shape is undecided.
  std::array<std::uint32_t, kMaxFan> L;
  L[0] = edge_from[0];
  for (std::size_t i = 1, e = 0; i <= k; ++i) {
    const std::uint32_t y = edge_to[e];
    if (i == k) {
      if (y != L[0]) return false;
      break;
    }
    if (y == L[0]) return false;  // a shorter cycle
    std::size_t found = kMaxFan;
    for (std::size_t j = 0; j < k; ++j)
      if (edge_from[j] == y) found = j;
    if (found == kMaxFan) return false;
    L[i] = y;
    e = found;
  }
  const double nlen = nsum.norm();
  if (!(nlen > 0)) return false;
  const Vec3 n = nsum / nlen;
  // An orthonormal basis (e1, e2) of the projection plane with e1 × e2 = n.
  const Vec3 helper = std::abs(n[0]) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 e1 = OpenMesh::cross(helper, n).normalized();
  const Vec3 e2 = OpenMesh::cross(n, e1);
  auto project = [&](const Vec3& d) { return P2{OpenMesh::dot(d, e1), OpenMesh::dot(d, e2)}; };

  // Fan faces upright, and the winding number of the link around p (crossings of the +x ray).
  std::array<P2, kMaxFan> Q;  // link vertices relative to p
  std::array<Vec3, kMaxFan> R;
  for (std::size_t i = 0; i < k; ++i) {
    R[i] = s.pos[L[i]] - c.p;
    Q[i] = project(R[i]);
  }
  int winding = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t j = i + 1 == k ? 0 : i + 1;
    if (!projects_upright(R[i], R[j], Q[i], Q[j])) return false;
    // A counter-clockwise edge crossing y = 0 upwards does so at x = cross(a, b) / (b.y - a.y) > 0,
    // downwards at x < 0: the upward crossings are the winding number.
    winding += Q[i].y <= 0 && Q[j].y > 0;
  }
  if (winding != 1) return false;
  double radius2 = 0;
  for (std::size_t i = 0; i < k; ++i) radius2 = std::max(radius2, len2(Q[i]));
  const double tol = kAngleEps * radius2;

  // Strict convexity at each link vertex; the polygon is convex when it holds at all of them
  // (a simple, locally convex polygon), else each convex corner checks the whole link itself.
  std::array<std::uint8_t, kMaxFan> convex;
  bool all_convex = true;
  for (std::size_t i = 0; i < k; ++i) {
    const P2 d_next = Q[i + 1 == k ? 0 : i + 1] - Q[i], d_prev = Q[i == 0 ? k - 1 : i - 1] - Q[i];
    const double cr = cross(d_next, d_prev);
    convex[i] = cr > tol;
    all_convex = all_convex && convex[i];
  }
  // Each link vertex l whose corner cone holds the whole link polygon clears its 2-ring faces by
  // the cone test; the other faces are left in sc.ring2_ids for the exact test.
  sc.ring2_ids.clear();
  sc.ring2_cleared.clear();
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t in = i + 1 == k ? 0 : i + 1, ip = i == 0 ? k - 1 : i - 1;
    const std::uint32_t l = L[i], nxt = L[in], prev = L[ip];
    const P2 d_next = Q[in] - Q[i], d_prev = Q[ip] - Q[i];
    bool cone_holds_link = convex[i];
    if (cone_holds_link && !all_convex)
      for (std::size_t w = 0; w < k && cone_holds_link; ++w) {
        if (w == i || w == in || w == ip) continue;
        const P2 dx = Q[w] - Q[i];
        cone_holds_link = cross(d_next, dx) >= 0 && cross(dx, d_prev) >= 0;
      }
    // A corner that is not strictly convex (reflex or flat): a 2-ring face with both rays in
    // C = {right of the line along d_next and left of the line along d_prev} (the outside of the
    // corner, all of it when that is under 180°) misses the two fan faces at l, which lie on the
    // other sides of those lines; every other fan face must lie on the inner side of one of them.
    const bool reflex_separated = !convex[i] && far_faces_inside(Q, k, i, d_next, d_prev);
    s.for_each_face(l, [&](std::uint32_t g) {
      const std::uint32_t* t = &s.tri[3 * g];
      if (t[0] == u || t[1] == u || t[2] == u || t[0] == v || t[1] == v || t[2] == v) return;  // fan or dying
      // A face holding nxt is tested at nxt or further on (a face's link vertices cannot hold every
      // successor for k >= 4), e.g. the one across l → nxt as the one across prev → l at nxt.
      if (t[0] == nxt || t[1] == nxt || t[2] == nxt) return;
      if (!convex[i] && !reflex_separated) {
        sc.ring2_ids.push_back(g);
        return;
      }
      // G = (l, a, b) counter-clockwise; its cone at l runs from da to db. A ray of G along a link
      // edge (b == nxt: the face across l → nxt; a == prev: across prev → l) is a shared boundary
      // ray, exactly equal by construction.
      const int at = t[0] == l ? 0 : t[1] == l ? 1 : 2;
      const std::uint32_t a = t[(at + 1) % 3], b = t[(at + 2) % 3];
      const P2 da = (a == prev ? Q[ip] : project(s.pos[a] - c.p)) - Q[i];
      const P2 db = (b == nxt ? Q[in] : project(s.pos[b] - c.p)) - Q[i];
      bool clears = a != nxt && b != prev &&  // a link edge's own direction again: not a 2-manifold fan
                    robustly_cw(db, da, tol);  // positive orientation
      if (clears && convex[i])  // G's cone and the polygon's (d_next → d_prev) disjoint
        clears = (a == prev || outside_cone(d_next, d_prev, da, tol)) && (b == nxt || outside_cone(d_next, d_prev, db, tol)) &&
                 (b == nxt || outside_cone(da, db, d_next, tol)) && (a == prev || outside_cone(da, db, d_prev, tol)) &&
                 (cone_holds_link || far_faces_beside(Q, k, i, da, db));
      else if (clears)  // G's cone inside C (C convex: both rays inside suffice)
        clears = (a == prev || (cross(d_prev, da) >= 0 && cross(da, d_next) >= 0)) &&
                 (b == nxt || (cross(d_prev, db) >= 0 && cross(db, d_next) >= 0));
      (clears ? sc.ring2_cleared : sc.ring2_ids).push_back(g);
    });
  }
  // A face cleared at one of its link vertices needs no exact test from another.
  if (!sc.ring2_ids.empty() && !sc.ring2_cleared.empty())
    sc.ring2_ids.erase(std::remove_if(sc.ring2_ids.begin(), sc.ring2_ids.end(),
                                      [&](std::uint32_t g) {
                                        return std::find(sc.ring2_cleared.begin(), sc.ring2_cleared.end(), g) !=
                                               sc.ring2_cleared.end();
                                      }),
                       sc.ring2_ids.end());
  return true;
}

}  // namespace meshprep::decimate_detail
