// Vertex classes, the input's feature polylines, and the tangential relaxation + projection of
// the remesh stage. Relaxation is Jacobi (new positions from old ones, in parallel): a smooth
// vertex moves towards the area-weighted centroid of its faces within its tangent plane and is
// projected to the reference (closest point by a local walk from the face it projected to last
// time, remesh_project.cpp); a
// line vertex moves towards the midpoint of its two line neighbours and is projected to the
// input's feature polyline by a walk along the line; corners and line ends stay. A move that would
// flip a face or give it an angle under 0.05° (unless it had a smaller one) is undone for that
// face's vertices (repeated to a fixpoint).
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/remesh/detail.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace meshprep::remesh_detail {

namespace {


}  // namespace

Vec3 FeatureSegments::project(const Vec3& p, int& seg) const {
  if (seg < 0 || std::size_t(seg) >= ends.size()) return p;
  Vec3 best = geom::closest_point_on_segment(p, ends[seg][0], ends[seg][1]);
  double best_d = (best - p).sqrnorm();
  for (std::size_t step = 0; step < ends.size(); ++step) {
    int improved = -1;
    Vec3 cand_best;
    for (int k = 0; k < 2; ++k) {
      const int n = next[seg][k];
      if (n < 0) continue;
      const Vec3 q = geom::closest_point_on_segment(p, ends[n][0], ends[n][1]);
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
    const Vec3 q = geom::closest_point_on_segment(p, ends[i][0], ends[i][1]);
    const double d = (q - p).sqrnorm();
    if (d < best_any_d) best_any_d = d, best_any = int(i);
    const Vec3 sd = ends[i][1] - ends[i][0];
    const double sl = sd.norm();
    if (dl > 0 && sl > 0 && std::abs(OpenMesh::dot(sd, dir)) >= 0.99 * sl * dl && d < best_d) best_d = d, best = int(i);
  }
  return best >= 0 ? best : best_any;
}

void classify_vertices(State& s, double corner_angle_deg) {
  const double cos_corner = std::cos(geom::deg_to_rad(corner_angle_deg));
  for (auto v : s.mesh.vertices()) s.mesh.property(s.vclass, v) = std::uint8_t(classify_vertex(s, v, cos_corner));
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
  // Buffers kept in the state across rounds (no fresh pages per round).
  RelaxBuffers& buf = s.relax;
  buf.fv.resize(3 * nf);
  buf.fnormal.resize(nf);
  buf.fcentroid.resize(nf);
  buf.farea.resize(nf);
  buf.pos.resize(nv);
  buf.revert.assign(nv, 0);
  std::vector<int>& fv = buf.fv;
  std::vector<Vec3>&fnormal = buf.fnormal, &fcentroid = buf.fcentroid, &pos = buf.pos;
  std::vector<double>& farea = buf.farea;
  const Vec3* pts = m.points();
  parallel_for_each_index(nf, [&](std::size_t i) {
    const FaceHandle f(static_cast<int>(i));
    if (m.status(f).deleted()) {
      fv[3 * i] = -1;
      return;
    }
    const HalfedgeHandle h = m.halfedge_handle(f), hn = m.next_halfedge_handle(h);
    const int ia = m.from_vertex_handle(h).idx(), ib = m.to_vertex_handle(h).idx(), ic = m.to_vertex_handle(hn).idx();
    fv[3 * i] = ia, fv[3 * i + 1] = ib, fv[3 * i + 2] = ic;
    const Vec3 &pa = pts[ia], &pb = pts[ib], &pc = pts[ic];
    const Vec3 n = geom::triangle_normal_unnormalized(pa, pb, pc);
    const double len = n.norm();
    farea[i] = 0.5 * len;
    fnormal[i] = len > 0 ? n / len : Vec3(0, 0, 0);
    fcentroid[i] = (pa + pb + pc) / 3.0;
  });
  const double lambda = s.params.relaxation;
  const bool project = s.params.project && s.ref;
  parallel_for_each_index(nv, [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    const Vec3 p = pts[i];
    pos[i] = p;
    const VertexClass c = s.cls(v);
    if (c == VertexClass::Corner || c == VertexClass::LineEnd || s.locked(v) || m.status(v).deleted() || m.is_isolated(v)) return;
    if (c == VertexClass::Line) {
      Vec3 sum(0, 0, 0);
      int k = 0;
      for (auto oh : m.voh_range(v))
        if (s.is_feature(m.edge_handle(oh))) sum += pts[m.to_vertex_handle(oh).idx()], ++k;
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
    for (auto oh : m.voh_range(v)) {
      const FaceHandle f = m.face_handle(oh);
      if (!f.is_valid()) continue;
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
      // A closest point on a sheet facing away (the other side of a thin wall) is no projection
      // of this vertex: the nearest on a sheet facing its way is (a split's midpoint that sags
      // past the other wall comes back to its own); none: it stays where it is.
      const ClosestPoint cp = s.walk.closest_point_facing(q, m.property(s.hint_face, v), normal, 0.5);
      if (!cp.found) return;
      q = cp.point;
      m.property(s.hint_face, v) = cp.face;
    }
    pos[i] = q;
  });
  // Undo moves that flip or degenerate a face, to a fixpoint: a full parallel pass, then only the
  // faces around the vertices just moved back (all moves undone is the old, valid state, so this
  // terminates).
  const double min_angle = geom::deg_to_rad(0.05), cot_min = 1.0 / std::tan(min_angle);
  auto face_ok = [&](std::size_t f) {
    const int* vs = &fv[3 * f];
    const Vec3 &a = pos[vs[0]], &b = pos[vs[1]], &c = pos[vs[2]];
    const Vec3& old_n = fnormal[f];
    const Vec3 n = geom::triangle_normal_unnormalized(a, b, c);
    // A face that had no normal (zero area) only has to get no worse in its smallest angle.
    if (old_n.sqrnorm() != 0 && !(OpenMesh::dot(n, old_n) > 0)) return false;
    if (all_angles_at_least(a, b, c, n.norm(), cot_min, min_angle)) return true;
    return geom::triangle_angles(a, b, c).min() >= geom::triangle_angles(pts[vs[0]], pts[vs[1]], pts[vs[2]]).min();
  };
  std::vector<std::uint8_t>& revert = buf.revert;
  parallel_for_each_index(nf, [&](std::size_t i) {
    if (fv[3 * i] < 0 || face_ok(i)) return;
    for (int k = 0; k < 3; ++k) std::atomic_ref<std::uint8_t>(revert[std::size_t(fv[3 * i + k])]).store(1, std::memory_order_relaxed);
  });
  // Each vertex is moved back once and queued once (its position then equals the old one).
  std::vector<int> pending, next;
  std::size_t reverted = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    if (!revert[i] || pos[i] == pts[i]) continue;
    pos[i] = pts[i];
    pending.push_back(int(i));
    ++reverted;
  }
  while (!pending.empty()) {
    next.clear();
    for (const int vi : pending)
      for (auto f : m.vf_range(VertexHandle(vi))) {
        const std::size_t fi = std::size_t(f.idx());
        if (face_ok(fi)) continue;
        for (int k = 0; k < 3; ++k) {
          const int w = fv[3 * fi + k];
          if (pos[w] != pts[w]) {
            pos[w] = pts[w];
            next.push_back(w);
            ++reverted;
          }
        }
      }
    pending.swap(next);
  }
  parallel_for_each_index(nv, [&](std::size_t i) { m.set_point(VertexHandle(static_cast<int>(i)), pos[i]); });
  return reverted;
}

}  // namespace meshprep::remesh_detail
