// Legality of one edge collapse and its commit, on the flat index buffer. The veto checks follow
// OpenMesh's Decimater modules (ModNormalFlipping, ModAspectRatio) and the topological link
// condition of Dey et al. 1999 (the common neighbours of the two endpoints are exactly the
// vertices opposite the edge); a local test of the new fan against its 2-ring faces refuses
// self-intersections the collapse would create (after a cheaper projection certificate,
// decimate_embedding.cpp, has cleared what it can).
#include "pipeline/core/geometry.h"
#include "pipeline/core/triangle_bvh.h"
#include "pipeline/decimate/detail.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace meshprep::decimate_detail {

// decimate_bound.cpp
Verdict check_error_bound(const State& s, Scratch& sc, const Candidate& c);
void commit_error_bound(State& s, const Scratch& sc, const Candidate& c);

namespace {

bool has_vertex(const State& s, std::uint32_t f, std::uint32_t v) {
  const std::uint32_t* t = &s.tri[3 * f];
  return t[0] == v || t[1] == v || t[2] == v;
}

void push_unique(std::vector<std::uint32_t>& list, std::uint32_t x) {
  if (std::find(list.begin(), list.end(), x) == list.end()) list.push_back(x);
}

// Positions of face f after the collapse (from and to both at p).
std::array<Vec3, 3> moved_face(const State& s, std::uint32_t f, const Candidate& c) {
  std::array<Vec3, 3> q;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t w = s.tri[3 * f + k];
    q[k] = (w == c.from || w == c.to) ? c.p : s.pos[w];
  }
  return q;
}

std::array<Vec3, 3> current_face(const State& s, std::uint32_t f) {
  return {s.pos[s.tri[3 * f]], s.pos[s.tri[3 * f + 1]], s.pos[s.tri[3 * f + 2]]};
}

}  // namespace

// Link condition plus the duplicate-face test; fills ring_a (around from), ring_b (around to)
// and fan (the surviving faces around both, whose geometry the collapse changes).
bool link_ok(const State& s, Scratch& sc, const Candidate& c) {
  const std::uint32_t u = c.from, v = c.to;
  sc.ring_a.clear();
  sc.ring_b.clear();
  sc.fan.clear();
  std::uint32_t opposite[2] = {kNone, kNone};
  int shared_faces = 0;
  bool ok = true;
  s.for_each_face(u, [&](std::uint32_t f) {
    for (int k = 0; k < 3; ++k)
      if (const std::uint32_t w = s.tri[3 * f + k]; w != u) push_unique(sc.ring_a, w);
    if (!has_vertex(s, f, v)) {
      sc.fan.push_back(f);
      return;
    }
    if (shared_faces == 2) ok = false;
    else
      for (int k = 0; k < 3; ++k)
        if (const std::uint32_t w = s.tri[3 * f + k]; w != u && w != v) opposite[shared_faces] = w;
    ++shared_faces;
  });
  s.for_each_face(v, [&](std::uint32_t f) {
    for (int k = 0; k < 3; ++k)
      if (const std::uint32_t w = s.tri[3 * f + k]; w != v) push_unique(sc.ring_b, w);
    if (!has_vertex(s, f, u)) sc.fan.push_back(f);
  });
  if (!ok || shared_faces == 0) return false;
  // A boundary edge has one face; two boundary vertices joined by an interior edge would pinch.
  if (s.boundary[u] && s.boundary[v] && shared_faces != 1) return false;
  int common = 0;
  for (std::uint32_t w : sc.ring_a) {
    if (w == v || std::find(sc.ring_b.begin(), sc.ring_b.end(), w) == sc.ring_b.end()) continue;
    if (w != opposite[0] && w != opposite[1]) return false;
    ++common;
  }
  if (common != shared_faces) return false;
  // A face of from's fan must not become a copy of a face of to's fan (tetrahedron-like pockets).
  for (std::uint32_t f : sc.fan) {
    if (!has_vertex(s, f, u)) continue;
    for (std::uint32_t g : sc.fan) {
      if (g == f || has_vertex(s, g, u)) continue;
      int same = 0;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t w = s.tri[3 * f + k];
        same += has_vertex(s, g, w == u ? v : w);
      }
      if (same == 3) return false;
    }
  }
  return true;
}

namespace {

double quality(const std::array<Vec3, 3>& q) {
  const double l2 = (q[1] - q[0]).sqrnorm() + (q[2] - q[1]).sqrnorm() + (q[0] - q[2]).sqrnorm();
  return l2 > 0 ? 4 * std::sqrt(3.0) * geom::triangle_area(q[0], q[1], q[2]) / l2 : 0;
}

// The product of the two longest squared edges of q. The smallest angle is opposite the shortest
// edge, and sin(angle) = 2·area / (product of the two edges at it): sin² of the smallest angle is
// |n|² / this (n the unnormalised normal), no trigonometry and no square root.
double two_longest_edges2(const std::array<Vec3, 3>& q) {
  const double l0 = (q[1] - q[0]).sqrnorm(), l1 = (q[2] - q[1]).sqrnorm(), l2 = (q[0] - q[2]).sqrnorm();
  return l0 < l1 ? (l0 < l2 ? l1 * l2 : l0 * l1) : (l1 < l2 ? l0 * l2 : l0 * l1);
}

// "As thin" with a slack of 0.1% in sin² (0.05% in angle): a sliver between two circles whose
// bottom vertex moves one step along its circle is the same sliver, skewed by a few 1e-6.
constexpr double kThinSlack = 1e-3;

// sin² of the smallest angle of the thinnest face around from or to before the collapse (the
// two faces it removes included); 0 when one has no area.
double thinnest_before(const State& s, const Candidate& c) {
  double thinnest = 1;
  for (const std::uint32_t w : {c.from, c.to})
    s.for_each_face(w, [&](std::uint32_t f) {
      if (w == c.to && has_vertex(s, f, c.from)) return;  // seen around from
      const std::array<Vec3, 3> o = current_face(s, f);
      const double l = two_longest_edges2(o);
      thinnest = std::min(thinnest, l > 0 ? geom::triangle_normal_unnormalized(o[0], o[1], o[2]).sqrnorm() / l : 0.0);
    });
  return thinnest;
}

// Also records each fan face's corner and its unnormalised normals after and before in
// sc.fan_corners (for fold_ok).
Verdict shape_ok(const State& s, Scratch& sc, const Candidate& c) {
  const DecimateParams& prm = *s.params;
  const double sin_min = std::sin(geom::deg_to_rad(prm.degenerate_angle_deg)), sin2_min = sin_min * sin_min;
  const double cos_normal = prm.max_normal_deviation_deg > 0 ? std::cos(geom::deg_to_rad(prm.max_normal_deviation_deg)) : 0;
  const bool to_moves = c.p != s.pos[c.to];
  double thinnest_new = 1;  // sin² of the smallest angle of a new face under the degenerate angle
  sc.fan_corners.clear();
  for (std::uint32_t f : sc.fan) {
    const std::uint32_t* t = &s.tri[3 * f];
    const int at = t[0] == c.from || t[0] == c.to ? 0 : t[1] == c.from || t[1] == c.to ? 1 : 2;
    const std::array<Vec3, 3> o = current_face(s, f);
    const Vec3 nou = geom::triangle_normal_unnormalized(o[0], o[1], o[2]);
    if (!to_moves && t[at] != c.from) {  // geometry unchanged
      sc.fan_corners.push_back({t[at], t[(at + 1) % 3], t[(at + 2) % 3], nou, nou});
      continue;
    }
    const std::array<Vec3, 3> q = moved_face(s, f, c);
    const Vec3 nu = geom::triangle_normal_unnormalized(q[0], q[1], q[2]);
    const double n2 = nu.sqrnorm(), l2 = two_longest_edges2(q);
    if (n2 == 0) return Verdict::Degenerate;
    if (n2 < sin2_min * l2) thinnest_new = std::min(thinnest_new, n2 / l2);
    sc.fan_corners.push_back({t[at], t[(at + 1) % 3], t[(at + 2) % 3], nu, nou});
    if (nou.sqrnorm() > 0) {
      const double d = OpenMesh::dot(nu, nou);  // the cosine times both lengths
      if (d <= 0) return Verdict::Flip;
      if (prm.max_normal_deviation_deg > 0 && d < cos_normal * std::sqrt(nu.sqrnorm() * nou.sqrnorm()))
        return Verdict::Normal;
    }
    if (prm.min_triangle_quality > 0) {
      const double qn = quality(q);
      if (qn < prm.min_triangle_quality && qn < quality(o)) return Verdict::Quality;
    }
    if (prm.max_aspect_ratio > 0) {
      const double an = geom::aspect_ratio(q[0], q[1], q[2]);
      if (an > prm.max_aspect_ratio && an > geom::aspect_ratio(o[0], o[1], o[2])) return Verdict::Quality;
    }
  }
  // A face under the degenerate angle: refused unless one at least as thin was there before (a
  // CAD tessellation's slivers must not freeze their neighbourhood; collapsing their short edges
  // is how they go).
  if (thinnest_new < 1 && thinnest_new < (1 - kThinSlack) * thinnest_before(s, c)) return Verdict::Degenerate;
  return Verdict::Ok;
}

// Would two faces meet at a dihedral angle (between normals) above max_fold_angle_deg across an
// edge of the new fan, where they met at a smaller one before? Each face's own turn is bounded
// by the flip test, but two neighbours turning towards each other make a fin (decimating the
// Ahmed body to 20% gave 15 edges above 150°, the input none). After shape_ok (sc.fan_corners).
//  - Between two fan faces: every new fan face holds `to`, so two share an edge exactly when
//    one's vertex after `to` is the other's before it; compared with the sharpest such pair of
//    the same endpoint's faces before.
//  - Across a link edge a → b, against the unchanged face outside: new <= old + the fan face's
//    turn, so a fan face that turned by under kFoldTurnDeg cannot fold beyond the limit unless
//    that edge was within kFoldTurnDeg of it already; only the others look the outside face up.
// The common case costs no square root: a fold needs a negative dot product whose square beats
// cos²(limit) times both squared lengths.
constexpr double kFoldTurnDeg = 5;

bool fold_ok(const State& s, Scratch& sc, const Candidate& c) {
  const double limit = s.params->max_fold_angle_deg;
  if (!(limit > 0) || limit >= 180) return true;
  const double cos_limit = std::cos(geom::deg_to_rad(limit));
  // Is the cosine of the angle between a and b below cos_limit?
  auto beyond = [&](const Vec3& a, const Vec3& b) {
    const double d = OpenMesh::dot(a, b), w = cos_limit * cos_limit * a.sqrnorm() * b.sqrnorm();
    return cos_limit >= 0 ? d < 0 || d * d < w : d < 0 && d * d > w;
  };
  auto cosine = [](const Vec3& a, const Vec3& b) {
    const double l = std::sqrt(a.sqrnorm() * b.sqrnorm());
    return l > 0 ? OpenMesh::dot(a, b) / l : 1.0;
  };
  bool internal_fold = false;
  for (const Scratch::FanCorner& x : sc.fan_corners)
    for (const Scratch::FanCorner& y : sc.fan_corners)
      internal_fold = internal_fold || (y.a == x.b && beyond(x.n_new, y.n_new));
  if (internal_fold) {
    double worst_new = 1, worst_old = 1;
    for (const Scratch::FanCorner& x : sc.fan_corners)
      for (const Scratch::FanCorner& y : sc.fan_corners) {
        if (y.a != x.b) continue;
        worst_new = std::min(worst_new, cosine(x.n_new, y.n_new));
        if (x.center == y.center) worst_old = std::min(worst_old, cosine(x.n_old, y.n_old));
      }
    if (worst_new < cos_limit && worst_new < worst_old) return false;
  }
  const double cos_turn = std::cos(geom::deg_to_rad(kFoldTurnDeg));
  for (const Scratch::FanCorner& x : sc.fan_corners) {
    const double d = OpenMesh::dot(x.n_new, x.n_old);
    if (d > 0 && d * d > cos_turn * cos_turn * x.n_new.sqrnorm() * x.n_old.sqrnorm()) continue;  // turned < kFoldTurnDeg
    bool folds = false;
    s.for_each_face(x.a, [&](std::uint32_t g) {
      if (folds || !has_vertex(s, g, x.b) || has_vertex(s, g, c.from) || has_vertex(s, g, c.to)) return;
      const std::array<Vec3, 3> q = current_face(s, g);
      const Vec3 n = geom::triangle_normal_unnormalized(q[0], q[1], q[2]);
      if (!beyond(x.n_new, n)) return;
      folds = cosine(x.n_new, n) < cosine(x.n_old, n);
    });
    if (folds) return false;
  }
  return true;
}

Aabb box_of(const std::array<Vec3, 3>& q) {
  Aabb b{q[0], q[0]};
  b.grow(q[1]);
  b.grow(q[2]);
  return b;
}

// Does the open segment s0-s1 pass through the interior of triangle q (unit normal n, zero for a
// degenerate q)? Touching within eps does not count (a shared vertex's neighbourhood always touches).
bool segment_crosses(const Vec3& s0, const Vec3& s1, const std::array<Vec3, 3>& q, const Vec3& n, double eps) {
  if (n.sqrnorm() == 0) return false;
  const double d0 = OpenMesh::dot(n, s0 - q[0]), d1 = OpenMesh::dot(n, s1 - q[0]);
  if ((d0 > -eps && d1 > -eps) || (d0 < eps && d1 < eps)) return false;
  const Vec3 x = s0 + (d0 / (d0 - d1)) * (s1 - s0);
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = q[(k + 1) % 3] - q[k];
    const double len = e.norm();
    if (OpenMesh::dot(OpenMesh::cross(e, x - q[k]), n) <= eps * len) return false;
  }
  return true;
}

TestFace test_face(const std::array<Vec3, 3>& q, const std::uint32_t* v) {
  TestFace t;
  t.q = q;
  t.v = v;
  t.box = box_of(q);
  return t;
}

// Does the box of segment a-b, grown by eps, meet `box`?
bool segment_meets_box(const Vec3& a, const Vec3& b, const Aabb& box, double eps) {
  for (int i = 0; i < 3; ++i)
    if (std::min(a[i], b[i]) > box.hi[i] + eps || std::max(a[i], b[i]) < box.lo[i] - eps) return false;
  return true;
}

bool faces_cross(TestFace& f, TestFace& g, double eps) {
  int shared = 0, fi = -1, gi = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (f.v[i] == g.v[j]) ++shared, fi = i, gi = j;
  if (shared == 0) return triangles_cross(f.q, g.q, eps);
  if (shared == 1) {
    // A crossing point lies on the segment and inside the triangle: boxes first.
    const Vec3 &f1 = f.q[(fi + 1) % 3], &f2 = f.q[(fi + 2) % 3], &g1 = g.q[(gi + 1) % 3], &g2 = g.q[(gi + 2) % 3];
    return (segment_meets_box(f1, f2, g.box, eps) && segment_crosses(f1, f2, g.q, g.normal(), eps)) ||
           (segment_meets_box(g1, g2, f.box, eps) && segment_crosses(g1, g2, f.q, f.normal(), eps));
  }
  // Sharing an edge: only a fold back onto the neighbour (dihedral ~180°) intersects.
  return OpenMesh::dot(f.normal(), g.normal()) < -0.9995;
}

// The 2-ring faces of the collapse: faces around the vertices of both 1-rings, minus every face
// around `from` or `to`, into sc.ring2_ids (with repeats).
void collect_ring2(const State& s, Scratch& sc, const Candidate& c) {
  sc.ring2_ids.clear();
  for (const auto* ring : {&sc.ring_a, &sc.ring_b})
    for (std::uint32_t w : *ring)
      if (w != c.from && w != c.to)
        s.for_each_face(w, [&](std::uint32_t g) {
          if (!has_vertex(s, g, c.from) && !has_vertex(s, g, c.to)) sc.ring2_ids.push_back(g);
        });
}

// The faces of sc.ring2_ids whose box meets the box of the changed fan, once each, into
// sc.ring2_geom. The few ids are deduplicated by sorting (no stamp array over all faces: its
// loads miss the cache).
void keep_near_fan(const State& s, Scratch& sc, const Candidate& c, bool to_moves) {
  std::sort(sc.ring2_ids.begin(), sc.ring2_ids.end());
  sc.ring2_ids.erase(std::unique(sc.ring2_ids.begin(), sc.ring2_ids.end()), sc.ring2_ids.end());
  Aabb fan_box{c.p, c.p};
  auto grow = [&](const std::vector<std::uint32_t>& ring) {
    for (std::uint32_t w : ring) fan_box.grow(s.pos[w]);
  };
  grow(sc.ring_a);
  if (to_moves) grow(sc.ring_b);
  sc.ring2_geom.clear();
  for (std::uint32_t g : sc.ring2_ids) {
    const std::array<Vec3, 3> r = current_face(s, g);
    if (fan_box.overlaps(box_of(r))) sc.ring2_geom.push_back(test_face(r, &s.tri[3 * g]));
  }
}

// Does no changed fan face cross a face of sc.ring2_geom?
bool fan_misses(const State& s, Scratch& sc, const Candidate& c, bool to_moves) {
  for (std::uint32_t f : sc.fan) {
    if (!to_moves && !has_vertex(s, f, c.from)) continue;
    std::uint32_t qv[3];
    for (int k = 0; k < 3; ++k) qv[k] = s.tri[3 * f + k] == c.from ? c.to : s.tri[3 * f + k];
    TestFace tf = test_face(moved_face(s, f, c), qv);
    const double eps = 1e-9 * std::sqrt((tf.box.hi - tf.box.lo).sqrnorm());
    for (TestFace& g : sc.ring2_geom)
      if (tf.box.overlaps(g.box) && faces_cross(tf, g, eps)) return false;
  }
  return true;
}

// The projection certificate (decimate_embedding.cpp) clears most of the 2-ring; the exact pair
// tests run on the rest (on all of it when the certificate does not apply).
bool self_intersection_free(const State& s, Scratch& sc, const Candidate& c) {
  const bool to_moves = c.p != s.pos[c.to];
  if (!s.certify_embedding || !fan_embedding_certified(s, sc, c)) collect_ring2(s, sc, c);
  if (sc.ring2_ids.empty()) return true;
  keep_near_fan(s, sc, c, to_moves);
  return sc.ring2_geom.empty() || fan_misses(s, sc, c, to_moves);
}

}  // namespace

Verdict check_collapse(const State& s, Scratch& sc, const Candidate& c) {
  if (c.feature_refused) return Verdict::Feature;
  if (s.plane_tol2 > 0 && c.error > s.plane_tol2 * (s.quadric[c.from].w + s.quadric[c.to].w)) return Verdict::Error;
  if (!link_ok(s, sc, c)) return Verdict::Link;
  if (const Verdict v = shape_ok(s, sc, c); v != Verdict::Ok) return v;
  if (!fold_ok(s, sc, c)) return Verdict::Fold;
  if (s.params->check_self_intersections && !self_intersection_free(s, sc, c)) return Verdict::SelfIntersection;
  if (s.max_error > 0) return check_error_bound(s, sc, c);
  return Verdict::Ok;
}

void commit_collapse(State& s, const Scratch& sc, const Candidate& c, PassTally& t) {
  const std::uint32_t u = c.from, v = c.to;
  if (s.max_error > 0) {
    commit_error_bound(s, sc, c);  // needs the pre-collapse fans
    t.max_point_distance = std::max(t.max_point_distance, sc.pending_point_distance);
  }
  s.for_each_face(u, [&](std::uint32_t f) {
    if (has_vertex(s, f, v)) {
      s.face_alive[f] = 0;
      s.tri[3 * f] = s.tri[3 * f + 1] = s.tri[3 * f + 2] = kNone;  // no vertex finds it any more
      ++t.faces_removed;
      return;
    }
    for (int k = 0; k < 3; ++k)
      if (s.tri[3 * f + k] == u) s.tri[3 * f + k] = v;
  });
  if (s.vclass[u] != std::uint8_t(VertexClass::Smooth)) {
    for (std::uint32_t w : sc.ring_a) {
      if (!s.features.contains(u, w)) continue;
      const int line = s.features.line(u, w);
      s.features.erase(u, w);
      if (w != v) s.features.insert(v, w, line);
    }
    // A line end merged along its edge: the kept vertex ends the line now, or, when it was the
    // line's other end, the line is gone.
    if (s.vclass[u] == std::uint8_t(VertexClass::LineEnd)) {
      std::uint8_t& kept = s.vclass[v];
      if (kept == std::uint8_t(VertexClass::Line)) kept = std::uint8_t(VertexClass::LineEnd);
      else if (kept == std::uint8_t(VertexClass::LineEnd)) kept = std::uint8_t(VertexClass::Smooth);
    }
  }
  s.pos[v] = c.p;
  s.quadric[v] += s.quadric[u];
  s.vertex_alive[u] = 0;
  s.merged_from[v] = u;
  s.locked[u] = s.locked[v] = 1;
  ++t.collapses;
  t.max_quadric_error = std::max(t.max_quadric_error, c.error);
}

}  // namespace meshprep::decimate_detail
