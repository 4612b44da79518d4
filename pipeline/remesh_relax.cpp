// Vertex classes, the input's feature polylines, and the tangential relaxation + projection of
// the remesh stage. Relaxation is Jacobi (new positions from old ones, in parallel): a smooth
// vertex moves towards the area-weighted centroid of its faces within its tangent plane and is
// projected to the reference (closest point, seeded by the face it projected to last time); a
// line vertex moves towards the midpoint of its two line neighbours and is projected to the
// input's feature polyline by a walk along the line; corners and line ends stay. A move that would
// flip a face or give it an angle under 0.05° (unless it had a smaller one) is undone for that
// face's vertices (repeated to a fixpoint).
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/remesh_detail.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace meshprep::remesh_detail {

namespace {

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  if (!(len2 > 0)) return a;
  const double t = std::clamp(OpenMesh::dot(p - a, ab) / len2, 0.0, 1.0);
  // Exact endpoints at the clamps: keeps corners and axis-aligned lines bit-exact.
  if (t == 0.0) return a;
  if (t == 1.0) return b;
  return a + t * ab;
}

}  // namespace

Vec3 FeatureSegments::project(const Vec3& p, int& seg) const {
  if (seg < 0 || std::size_t(seg) >= ends.size()) return p;
  Vec3 best = closest_on_segment(p, ends[seg][0], ends[seg][1]);
  double best_d = (best - p).sqrnorm();
  for (std::size_t step = 0; step < ends.size(); ++step) {
    int improved = -1;
    Vec3 cand_best;
    for (int k = 0; k < 2; ++k) {
      const int n = next[seg][k];
      if (n < 0) continue;
      const Vec3 q = closest_on_segment(p, ends[n][0], ends[n][1]);
      const double d = (q - p).sqrnorm();
      if (d < best_d) {
        best_d = d;
        cand_best = q;
        improved = n;
      }
    }
    if (improved < 0) break;
    seg = improved;
    best = cand_best;
  }
  return best;
}

int FeatureSegments::find(const Vec3& p, const Vec3& dir) const {
  const double dl = dir.norm();
  int best = -1, best_any = -1;
  double best_d = INFINITY, best_any_d = INFINITY;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const Vec3 q = closest_on_segment(p, ends[i][0], ends[i][1]);
    const double d = (q - p).sqrnorm();
    if (d < best_any_d) best_any_d = d, best_any = int(i);
    const Vec3 sd = ends[i][1] - ends[i][0];
    const double sl = sd.norm();
    if (dl > 0 && sl > 0 && std::abs(OpenMesh::dot(sd, dir)) >= 0.99 * sl * dl && d < best_d) best_d = d, best = int(i);
  }
  return best >= 0 ? best : best_any;
}

void classify_vertices(State& s, double corner_angle_deg) {
  Mesh& m = s.mesh;
  const double cos_corner = std::cos(geom::deg_to_rad(corner_angle_deg));
  for (auto v : m.vertices()) {
    int count = 0;
    Vec3 dirs[2];
    for (auto h : m.voh_range(v)) {
      if (!s.is_feature(m.edge_handle(h))) continue;
      if (count < 2) dirs[count] = (m.point(m.to_vertex_handle(h)) - m.point(v)).normalized();
      ++count;
    }
    VertexClass c = VertexClass::Smooth;
    if (count == 1) c = VertexClass::LineEnd;
    else if (count >= 3) c = VertexClass::Corner;
    else if (count == 2) c = -OpenMesh::dot(dirs[0], dirs[1]) < cos_corner ? VertexClass::Corner : VertexClass::Line;
    m.property(s.vclass, v) = std::uint8_t(c);
  }
}

void build_segments(State& s) {
  Mesh& m = s.mesh;
  s.segments.ends.clear();
  s.segments.next.clear();
  std::vector<int> seg_of_edge(m.n_edges(), -1);
  for (auto e : m.edges()) {
    if (!s.is_feature(e)) continue;
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    seg_of_edge[e.idx()] = int(s.segments.ends.size());
    s.segments.ends.push_back({m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h))});
    s.segments.next.push_back({-1, -1});
  }
  for (auto e : m.edges()) {
    const int sid = seg_of_edge[e.idx()];
    if (sid < 0) continue;
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    const VertexHandle ends[2] = {m.from_vertex_handle(h), m.to_vertex_handle(h)};
    for (int k = 0; k < 2; ++k) {
      if (s.cls(ends[k]) != VertexClass::Line) continue;
      for (auto oh : m.voh_range(ends[k])) {
        const int other = seg_of_edge[m.edge_handle(oh).idx()];
        if (other >= 0 && other != sid) s.segments.next[sid][k] = other;
      }
    }
  }
  for (auto v : m.vertices()) {
    int seg = -1;
    if (s.cls(v) == VertexClass::Line)
      for (auto oh : m.voh_range(v))
        if (seg_of_edge[m.edge_handle(oh).idx()] >= 0) seg = seg_of_edge[m.edge_handle(oh).idx()];
    m.property(s.hint_segment, v) = seg;
  }
}

std::size_t relax_and_project(State& s) {
  Mesh& m = s.mesh;
  const std::size_t nv = m.n_vertices(), nf = m.n_faces();
  std::vector<Vec3> fnormal(nf), fcentroid(nf);
  std::vector<double> farea(nf);
  parallel_for_each_index(nf, [&](std::size_t i) {
    const FaceHandle f(static_cast<int>(i));
    auto h = m.halfedge_handle(f);
    const Vec3 a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h)),
               c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    const Vec3 n = geom::triangle_normal_unnormalized(a, b, c);
    const double len = n.norm();
    farea[i] = 0.5 * len;
    fnormal[i] = len > 0 ? n / len : Vec3(0, 0, 0);
    fcentroid[i] = (a + b + c) / 3.0;
  });
  const double lambda = s.params.relaxation;
  const bool project = s.params.project && s.ref;
  std::vector<Vec3> pos(nv);
  parallel_for_each_index(nv, [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    const Vec3 p = m.point(v);
    pos[i] = p;
    const VertexClass c = s.cls(v);
    if (c == VertexClass::Corner || c == VertexClass::LineEnd || m.is_isolated(v)) return;
    if (c == VertexClass::Line) {
      Vec3 sum(0, 0, 0);
      int k = 0;
      for (auto oh : m.voh_range(v))
        if (s.is_feature(m.edge_handle(oh))) sum += m.point(m.to_vertex_handle(oh)), ++k;
      if (k != 2) return;
      Vec3 q = p + lambda * (0.5 * sum - p);
      int seg = m.property(s.hint_segment, v);
      if (s.params.project && seg >= 0) q = s.segments.project(q, seg);
      m.property(s.hint_segment, v) = seg;
      pos[i] = q;
      return;
    }
    Vec3 centroid(0, 0, 0), normal(0, 0, 0);
    double area = 0;
    for (auto f : m.vf_range(v)) {
      const std::size_t fi = std::size_t(f.idx());
      centroid += farea[fi] * fcentroid[fi];
      normal += farea[fi] * fnormal[fi];
      area += farea[fi];
    }
    const double nl = normal.norm();
    if (!(area > 0) || !(nl > 0)) return;
    normal /= nl;
    const Vec3 d = centroid / area - p;
    Vec3 q = p + lambda * (d - OpenMesh::dot(d, normal) * normal);
    if (project) {
      ReferenceSurface::QueryOptions o;
      o.hint_face = m.property(s.hint_face, v);
      o.preferred_normal = &normal;
      const ClosestPoint cp = s.ref->closest_point(q, o);
      // A closest point on a sheet facing away (the other side of a thin wall) is no projection
      // of this vertex: it stays where it is.
      if (cp.found && OpenMesh::dot(cp.normal, normal) < 0.5) return;
      if (cp.found) {
        q = cp.point;
        m.property(s.hint_face, v) = cp.face;
      }
    }
    pos[i] = q;
  });
  // Undo moves that flip or degenerate a face, to a fixpoint: a full parallel pass, then only the
  // faces around the vertices just moved back (all moves undone is the old, valid state, so this
  // terminates).
  const double min_angle = geom::deg_to_rad(0.05);
  auto face_ok = [&](FaceHandle f) {
    VertexHandle vs[3];
    int k = 0;
    for (auto fv : m.fv_range(f)) vs[k++] = fv;
    const Vec3 a = pos[vs[0].idx()], b = pos[vs[1].idx()], c = pos[vs[2].idx()];
    const Vec3& old_n = fnormal[std::size_t(f.idx())];
    // A face that had no normal (zero area) only has to get no worse in its smallest angle.
    if (old_n.sqrnorm() != 0 && !(OpenMesh::dot(geom::triangle_normal(a, b, c), old_n) > 0)) return false;
    const double after = geom::triangle_angles(a, b, c).min();
    if (after >= min_angle) return true;
    return after >= geom::triangle_angles(m.point(vs[0]), m.point(vs[1]), m.point(vs[2])).min();
  };
  std::vector<std::atomic<std::uint8_t>> revert(nv);
  parallel_for_each_index(nf, [&](std::size_t i) {
    const FaceHandle f(static_cast<int>(i));
    if (face_ok(f)) return;
    for (auto fv : m.fv_range(f)) revert[fv.idx()].store(1, std::memory_order_relaxed);
  });
  // Each vertex is moved back once and queued once (its position then equals the old one).
  std::vector<int> pending, next;
  std::size_t reverted = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    const VertexHandle v(static_cast<int>(i));
    if (!revert[i].load(std::memory_order_relaxed) || pos[i] == m.point(v)) continue;
    pos[i] = m.point(v);
    pending.push_back(int(i));
    ++reverted;
  }
  while (!pending.empty()) {
    next.clear();
    for (const int vi : pending)
      for (auto f : m.vf_range(VertexHandle(vi))) {
        if (face_ok(f)) continue;
        for (auto fv : m.fv_range(f))
          if (pos[fv.idx()] != m.point(fv)) {
            pos[fv.idx()] = m.point(fv);
            next.push_back(fv.idx());
            ++reverted;
          }
      }
    pending.swap(next);
  }
  parallel_for_each_index(nv, [&](std::size_t i) { m.set_point(VertexHandle(static_cast<int>(i)), pos[i]); });
  return reverted;
}

}  // namespace meshprep::remesh_detail
