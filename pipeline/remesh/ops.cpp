// Topological operations of the remesh stage (Botsch & Kobbelt 2004 §3): split edges longer than
// 4/3 L at their midpoint (not the short sides of a face with collinear corners), collapse edges shorter than 4/5 L into one endpoint (never creating an
// edge longer than 4/3 L, except in the needle pre-pass where the edge it replaces already was;
// link condition, no flipped or degenerate face, feature rules), and flip
// edges when that brings the four vertices closer to valence 6 (4 on the boundary); then flip
// non-Delaunay edges of slivers (a face under 10°) when that raises the pair's smallest angle. Properties are
// maintained by hand: e:feature / e:feature_line on the new and merged edges, v:class, sizes and
// projection hints on new vertices, f:region on new faces.
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/remesh/detail.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace meshprep::remesh_detail {

namespace {

constexpr double kMinAngleRad = 1.0 * M_PI / 180.0;  // a new face below this counts as degenerate
constexpr double kCollinearRad = 0.05 * M_PI / 180.0;  // a face below this has (nearly) collinear corners

bool degenerate(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = geom::triangle_normal_unnormalized(a, b, c);
  if (!(n.sqrnorm() > 0)) return true;
  return geom::triangle_angles(a, b, c).min() < kMinAngleRad;
}

}  // namespace

std::size_t split_long_edges(State& s, int max_passes) {
  Mesh& m = s.mesh;
  std::size_t total = 0;
  // A split changes no other existing edge, so the long edges of a pass are known up front: all
  // edges (tested in parallel) in the first pass, then only the halves of the edges split in the
  // previous pass and the edges it created. Same order, same result as testing every edge.
  auto is_long = [&](EdgeHandle e) {
    if (m.status(e).deleted() || s.locked(e)) return false;
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    const Vec3 pa = m.point(m.from_vertex_handle(h)), pb = m.point(m.to_vertex_handle(h));
    const double len = (pa - pb).norm();
    if (!(len > 4.0 / 3.0 * s.edge_target(h))) return false;
    // Not a short side of a face of (nearly) collinear corners: its midpoint lies on the line
    // too, so both new faces are as flat, and the new edge to the far corner is as long as the
    // one split and split in turn, pass after pass (a CAD cap of 0.001° beside a resampled blend
    // on a propeller blade: 2 splits a pass for 64 passes, a fan of 412 zero-area faces). Its
    // long side may be split (the new edges are shorter), or a flip takes the cap.
    for (const HalfedgeHandle g : {h, m.opposite_halfedge_handle(h)}) {
      if (!m.face_handle(g).is_valid()) continue;
      const Vec3 pc = m.point(m.to_vertex_handle(m.next_halfedge_handle(g)));
      if (std::max((pa - pc).norm(), (pb - pc).norm()) > len && geom::triangle_angles(pa, pb, pc).min() < kCollinearRad) return false;
    }
    return true;
  };
  std::vector<std::uint8_t> flag(m.n_edges());
  parallel_for_each_index(m.n_edges(), [&](std::size_t i) { flag[i] = is_long(EdgeHandle(static_cast<int>(i))); });
  std::vector<int> todo, split_now;
  for (std::size_t i = 0; i < flag.size(); ++i)
    if (flag[i]) todo.push_back(int(i));
  for (int pass = 0; pass < max_passes && !todo.empty(); ++pass) {
    std::size_t done = 0;
    const std::size_t ne = m.n_edges();
    split_now.clear();
    for (const int ei : todo) {
      const EdgeHandle e(ei);
      if (!is_long(e)) continue;
      const HalfedgeHandle h = m.halfedge_handle(e, 0);
      const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
      const bool feat = s.is_feature(e);
      const int line = s.line.is_valid() ? m.property(s.line, e) : -1;
      // Regions of the two faces and their opposite vertices, to label the four new faces.
      const HalfedgeHandle o = m.opposite_halfedge_handle(h);
      const FaceHandle f0 = m.face_handle(h), f1 = m.face_handle(o);
      const VertexHandle c0 = f0.is_valid() ? m.to_vertex_handle(m.next_halfedge_handle(h)) : VertexHandle();
      const int r0 = f0.is_valid() ? m.property(s.region, f0) : 0, r1 = f1.is_valid() ? m.property(s.region, f1) : 0;
      const Vec3 mid = 0.5 * (m.point(a) + m.point(b));
      const VertexHandle v = m.add_vertex(mid);
      m.split(e, v);
      m.property(s.size, v) = 0.5 * (m.property(s.size, a) + m.property(s.size, b));
      m.property(s.hint_face, v) = m.property(s.hint_face, a);
      m.property(s.vclass, v) = std::uint8_t(feat ? VertexClass::Line : VertexClass::Smooth);
      int seg = -1;
      if (feat) {
        seg = s.cls(a) == VertexClass::Line ? m.property(s.hint_segment, a)
              : s.cls(b) == VertexClass::Line ? m.property(s.hint_segment, b) : -1;
        if (seg < 0) seg = s.segments.find(mid, m.point(b) - m.point(a));
      }
      m.property(s.hint_segment, v) = seg;
      for (auto vh : m.voh_range(v)) {
        const VertexHandle w = vh.to();
        const EdgeHandle ve = vh.edge();
        const bool on_line = feat && (w == a || w == b);
        m.property(s.feature, ve) = on_line;
        if (s.line.is_valid()) m.property(s.line, ve) = on_line ? line : -1;
        if (const FaceHandle f = m.face_handle(vh); f.is_valid()) {
          bool has_c0 = false;
          for (auto fv : m.fv_range(f)) has_c0 |= fv == c0;
          m.property(s.region, f) = has_c0 ? r0 : r1;
        }
      }
      split_now.push_back(ei);
      ++done;
    }
    total += done;
    todo.swap(split_now);
    for (std::size_t i = ne; i < m.n_edges(); ++i) todo.push_back(int(i));
  }
  return total;
}

double split_excess(const State& s) {
  const Mesh& m = s.mesh;
  const double from_edges = parallel_reduce_range(
      m.n_edges(), 0.0,
      [&](std::size_t b, std::size_t e) {
        double sum = 0;
        for (std::size_t i = b; i < e; ++i) {
          const EdgeHandle eh(static_cast<int>(i));
          if (m.status(eh).deleted()) continue;
          const HalfedgeHandle h = m.halfedge_handle(eh, 0);
          const double len = (m.point(m.from_vertex_handle(h)) - m.point(m.to_vertex_handle(h))).norm();
          sum += std::max(0.0, len / s.edge_target(h) - 1.0);
        }
        return sum;
      },
      [](double x, double y) { return x + y; });
  const double wanted = parallel_reduce_range(
      m.n_faces(), 0.0,
      [&](std::size_t b, std::size_t e) {
        double sum = 0;
        for (std::size_t i = b; i < e; ++i) {
          const FaceHandle f(static_cast<int>(i));
          if (m.status(f).deleted()) continue;
          Vec3 q[3];
          double l = 0;
          int k = 0;
          for (auto v : m.fv_range(f)) q[k] = m.point(v), l += m.property(s.size, v) / 3.0, ++k;
          // Vertices of a mesh of equilateral faces of edge l over this face: half its faces.
          sum += 0.5 * geom::triangle_area(q[0], q[1], q[2]) / (std::sqrt(3.0) / 4.0 * l * l);
        }
        return sum;
      },
      [](double x, double y) { return x + y; });
  return from_edges / std::max(wanted, 1.0);
}

namespace {

// Whether collapsing h (from v0 into v1, v1 keeping its position) is allowed.
bool collapse_ok(State& s, HalfedgeHandle h, double hi, bool long_ok) {
  Mesh& m = s.mesh;
  const VertexHandle v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
  const EdgeHandle e = m.edge_handle(h);
  const VertexClass c0 = s.cls(v0), c1 = s.cls(v1);
  if (c0 == VertexClass::Corner || c0 == VertexClass::LineEnd || s.locked(v0)) return false;
  if (c0 == VertexClass::Line && (!s.is_feature(e) || c1 == VertexClass::Smooth)) return false;
  if (m.is_boundary(v0) && !m.is_boundary(e)) return false;
  // Cheap geometric test first: no new edge longer than hi (long_ok: unless the edge it replaces
  // already was).
  {
    const Vec3 p0 = m.point(v0), p1 = m.point(v1);
    const double hi2 = hi * hi;
    for (auto vv : m.vv_range(v0))
      if (vv != v1 && (m.point(vv) - p1).sqrnorm() > hi2 && !(long_ok && (m.point(vv) - p0).sqrnorm() > hi2)) return false;
  }
  if (!m.is_collapse_ok(h)) return false;
  // The two triangles that vanish: their opposite vertices must keep valence >= 3 and must not
  // carry two feature edges of the same triangle (a feature loop would fold into itself) unless
  // the triangle is a sliver (under 5°) of two feature paths along one line, which merge.
  const HalfedgeHandle o = m.opposite_halfedge_handle(h);
  const double sliver = geom::deg_to_rad(5.0);
  for (const HalfedgeHandle side : {h, o}) {
    if (!m.face_handle(side).is_valid()) continue;
    const HalfedgeHandle n = m.next_halfedge_handle(side);
    const VertexHandle opp = m.to_vertex_handle(n);
    if (s.is_feature(m.edge_handle(n)) && s.is_feature(m.edge_handle(m.next_halfedge_handle(n))) &&
        geom::triangle_angles(m.point(v0), m.point(v1), m.point(opp)).min() >= sliver)
      return false;
    if (m.valence(opp) <= 3) return false;
  }
  if (m.valence(v0) + m.valence(v1) <= 6 && !m.is_boundary(v0)) return false;  // tetrahedron-like
  return surviving_fan_ok(m, h);
}

// The cheap part of collapse_ok for every halfedge, in parallel and read-only: the edge is
// shorter than 4/5 L, the endpoint classes and the boundary allow the direction, and no new edge
// gets longer than 4/3 L. One circulation per vertex (its ring kept on the stack).
std::vector<std::uint8_t> collapse_prefilter(const State& s, double short_ratio, bool long_ok) {
  const Mesh& m = s.mesh;
  std::vector<std::uint8_t> may(m.n_halfedges(), 0);
  parallel_for_each_index(m.n_vertices(), [&](std::size_t i) {
    const VertexHandle v0(static_cast<int>(i));
    if (m.status(v0).deleted() || m.is_isolated(v0)) return;
    const VertexClass c0 = s.cls(v0);
    if (c0 == VertexClass::Corner || c0 == VertexClass::LineEnd || s.locked(v0)) return;
    constexpr int kRing = 48;
    VertexHandle ring[kRing];
    int n = 0;
    for (auto oh : m.voh_range(v0)) {
      if (n == kRing) { n = -1; break; }
      ring[n++] = m.to_vertex_handle(oh);
    }
    const bool boundary = m.is_boundary(v0);
    for (auto oh : m.voh_range(v0)) {
      const EdgeHandle e = m.edge_handle(oh);
      const HalfedgeHandle h = m.halfedge_handle(e, 0);
      const double target = s.edge_target(h);
      const double len = (m.point(m.from_vertex_handle(h)) - m.point(m.to_vertex_handle(h))).norm();
      if (!(len < short_ratio * target)) continue;
      const VertexHandle v1 = m.to_vertex_handle(oh);
      if (c0 == VertexClass::Line && (!s.is_feature(e) || s.cls(v1) == VertexClass::Smooth)) continue;
      if (boundary && !m.is_boundary(e)) continue;
      bool ok = true;
      if (n > 0) {
        const double hi = 4.0 / 3.0 * target, hi2 = hi * hi;
        const Vec3 p0 = m.point(v0), p1 = m.point(v1);
        for (int k = 0; k < n && ok; ++k)
          ok = ring[k] == v1 || !((m.point(ring[k]) - p1).sqrnorm() > hi2) ||
               (long_ok && (m.point(ring[k]) - p0).sqrnorm() > hi2);
      }
      may[std::size_t(oh.idx())] = ok;
    }
  });
  return may;
}

// Marks the edges whose collapse verdict a collapse into v1 (vl, vr: the vertices opposite the
// collapsed edge) may have changed: the edges at v1 and its neighbours (their rings, lengths and
// flags changed) and the edges of the faces at vl and vr (whose valence dropped).
void mark_after_collapse(const Mesh& m, VertexHandle v1, const VertexHandle (&opp)[2], std::vector<std::uint8_t>& dirty) {
  auto edges_at = [&](VertexHandle v) {
    for (auto oh : m.voh_range(v)) dirty[std::size_t(m.edge_handle(oh).idx())] = 1;
  };
  edges_at(v1);
  for (auto w : m.vv_range(v1)) edges_at(w);
  for (const VertexHandle x : opp) {
    if (!x.is_valid() || m.status(x).deleted()) continue;
    for (auto oh : m.voh_range(x))
      if (const HalfedgeHandle n = m.next_halfedge_handle(oh); m.face_handle(oh).is_valid())
        dirty[std::size_t(m.edge_handle(n).idx())] = 1;
  }
}

}  // namespace

// Serial in edge order, as Botsch & Kobbelt; the edges that cannot pass (collapse_prefilter) are
// skipped unless a collapse before them changed their neighbourhood (mark_after_collapse), so the
// result is the same as testing every edge in full.
bool surviving_fan_ok(const Mesh& m, HalfedgeHandle h) {
  const VertexHandle v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
  const Vec3 p1 = m.point(v1);
  // No flip, and no new face under 1° unless the fan already had a smaller angle (a sliver
  // neighbourhood of a CAD tessellation must be allowed to improve; the fan's smallest angle is
  // computed only when a new face is under 1°).
  double fan_min = -1;
  auto fan_min_angle = [&] {
    if (fan_min < 0) {
      fan_min = M_PI;
      for (auto fh : m.voh_range(v0)) {
        if (!m.face_handle(fh).is_valid()) continue;
        const VertexHandle b = m.to_vertex_handle(fh), c = m.to_vertex_handle(m.next_halfedge_handle(fh));
        fan_min = std::min(fan_min, geom::triangle_angles(m.point(v0), m.point(b), m.point(c)).min());
      }
    }
    return fan_min;
  };
  static const double cot_min = 1.0 / std::tan(kMinAngleRad);
  for (auto fh : m.voh_range(v0)) {
    const FaceHandle f = m.face_handle(fh);
    if (!f.is_valid()) continue;
    const VertexHandle b = m.to_vertex_handle(fh), c = m.to_vertex_handle(m.next_halfedge_handle(fh));
    if (b == v1 || c == v1) continue;
    const Vec3 pa = m.point(v0), pb = m.point(b), pc = m.point(c);
    const Vec3 before = geom::triangle_normal(pa, pb, pc), after = geom::triangle_normal(p1, pb, pc);
    const Vec3 nu = geom::triangle_normal_unnormalized(p1, pb, pc);
    if (!(nu.sqrnorm() > 0)) return false;
    if (!all_angles_at_least(p1, pb, pc, nu.norm(), cot_min, kMinAngleRad) &&
        geom::triangle_angles(p1, pb, pc).min() < fan_min_angle())
      return false;
    if (OpenMesh::dot(before, after) < 0.5) return false;  // turns by more than 60°
  }
  return true;
}

bool flip_raises_min_angle(const Mesh& m, EdgeHandle e, double below, double min_gain) {
  const auto [h, o, a, b, c, d] = edge_quad(m, e);
  const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
  const double q_before = std::min(geom::triangle_angles(pb, pa, pc).min(), geom::triangle_angles(pa, pb, pd).min());
  if (q_before >= below) return false;
  if (m.valence(a) <= 3 || m.valence(b) <= 3 || !m.is_flip_ok(e)) return false;
  const Vec3 n0 = geom::triangle_normal(pb, pa, pc), n1 = geom::triangle_normal(pa, pb, pd);
  const Vec3 m0 = geom::triangle_normal(pc, pd, pa), m1 = geom::triangle_normal(pd, pc, pb);
  const Vec3 avg = n0 + n1;
  if (OpenMesh::dot(m0, avg) <= 0 || OpenMesh::dot(m1, avg) <= 0) return false;
  if (geom::angle_between(m0, m1) > geom::angle_between(n0, n1) + geom::deg_to_rad(5)) return false;
  const double q_after = std::min(geom::triangle_angles(pc, pd, pa).min(), geom::triangle_angles(pd, pc, pb).min());
  return q_after > q_before + min_gain;
}

void collapse_keeping_features(State& s, HalfedgeHandle h, VertexHandle opp[2]) {
  Mesh& m = s.mesh;
  // Feature flags of the edges that merge: (v0, vl) into (v1, vl), (v0, vr) into (v1, vr).
  const VertexHandle v1 = m.to_vertex_handle(h);
  bool feat[2] = {false, false};
  int line[2] = {-1, -1};
  const HalfedgeHandle sides[2] = {h, m.opposite_halfedge_handle(h)};
  for (int k = 0; k < 2; ++k) {
    opp[k] = VertexHandle();
    if (!m.face_handle(sides[k]).is_valid()) continue;
    const HalfedgeHandle n = m.next_halfedge_handle(sides[k]), p = m.next_halfedge_handle(n);
    opp[k] = m.to_vertex_handle(n);
    const EdgeHandle en = m.edge_handle(n), ep = m.edge_handle(p);
    feat[k] = s.is_feature(en) || s.is_feature(ep);
    if (s.line.is_valid()) line[k] = s.is_feature(en) ? m.property(s.line, en) : m.property(s.line, ep);
  }
  m.collapse(h);
  for (int k = 0; k < 2; ++k) {
    if (!opp[k].is_valid()) continue;
    const HalfedgeHandle vh = m.find_halfedge(v1, opp[k]);
    if (!vh.is_valid()) continue;
    m.property(s.feature, m.edge_handle(vh)) = feat[k];
    if (s.line.is_valid()) m.property(s.line, m.edge_handle(vh)) = feat[k] ? line[k] : -1;
  }
}

std::size_t collapse_short_edges(State& s, double short_ratio, bool long_ok) {
  Mesh& m = s.mesh;
  std::size_t done = 0;
  const std::size_t ne = m.n_edges();
  const std::vector<std::uint8_t> may = collapse_prefilter(s, short_ratio, long_ok);
  std::vector<std::uint8_t> dirty(ne, 0);
  for (std::size_t i = 0; i < ne; ++i) {
    if (!may[2 * i] && !may[2 * i + 1] && !dirty[i]) continue;
    const EdgeHandle e(static_cast<int>(i));
    if (m.status(e).deleted()) continue;
    HalfedgeHandle h = m.halfedge_handle(e, 0);
    const double target = s.edge_target(h);
    const double len = (m.point(m.from_vertex_handle(h)) - m.point(m.to_vertex_handle(h))).norm();
    if (!(len < short_ratio * target)) continue;
    const double hi = 4.0 / 3.0 * target;
    // Remove the less constrained endpoint (a smooth vertex before a line vertex).
    const HalfedgeHandle h0 = h, h1 = m.opposite_halfedge_handle(h);
    const int rank0 = int(s.cls(m.from_vertex_handle(h0))), rank1 = int(s.cls(m.from_vertex_handle(h1)));
    const HalfedgeHandle first = rank1 < rank0 ? h1 : h0, second = rank1 < rank0 ? h0 : h1;
    if (collapse_ok(s, first, hi, long_ok)) h = first;
    else if (collapse_ok(s, second, hi, long_ok)) h = second;
    else continue;
    const VertexHandle v1 = m.to_vertex_handle(h);
    VertexHandle opp[2];
    collapse_keeping_features(s, h, opp);
    mark_after_collapse(m, v1, opp, dirty);
    ++done;
  }
  return done;
}

namespace {

// A flip pass in edge order: wanted(e) (read-only) is evaluated for every edge in parallel first;
// the serial pass then tests again, and flips, only the edges it wanted and the edges whose
// verdict an earlier flip may have changed (the edges of the faces around the flipped quad's four
// vertices: their quads, valences and rings are the only inputs that changed), so the result is
// the same as testing every edge serially. flipped(quad) updates the caller's own state.
template <class Wanted, class Flipped>
std::size_t flip_pass(Mesh& m, Wanted&& wanted, Flipped&& flipped) {
  const std::size_t ne = m.n_edges();
  std::vector<std::uint8_t> want(ne), dirty(ne, 0);
  parallel_for_each_index(ne, [&](std::size_t i) { want[i] = wanted(EdgeHandle(static_cast<int>(i))); });
  std::size_t done = 0;
  for (std::size_t i = 0; i < ne; ++i) {
    if (!want[i] && !dirty[i]) continue;
    const EdgeHandle e(static_cast<int>(i));
    if (!wanted(e)) continue;
    const EdgeQuad q = edge_quad(m, e);
    m.flip(e);
    flipped(q);
    for (const VertexHandle x : {q.a, q.b, q.c, q.d})
      for (auto oh : m.voh_range(x)) {
        dirty[std::size_t(m.edge_handle(oh).idx())] = 1;
        if (m.face_handle(oh).is_valid()) dirty[std::size_t(m.edge_handle(m.next_halfedge_handle(oh)).idx())] = 1;
      }
    ++done;
  }
  return done;
}

}  // namespace

std::size_t flip_to_valence(State& s) {
  Mesh& m = s.mesh;
  // Valences and targets in flat arrays, updated by each flip (no circulation per test).
  std::vector<int> valence(m.n_vertices()), tgt(m.n_vertices());
  parallel_for_each_index(m.n_vertices(), [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    if (m.status(v).deleted()) return;
    valence[i] = int(m.valence(v));
    tgt[i] = m.is_boundary(v) ? 4 : 6;
  });
  auto target = [&](VertexHandle v) { return tgt[std::size_t(v.idx())]; };
  auto wanted = [&](EdgeHandle e) {
    if (m.status(e).deleted() || s.is_feature(e) || m.is_boundary(e) || s.locked(e)) return false;
    const auto [h, o, a, b, c, d] = edge_quad(m, e);
    const int va = valence[a.idx()], vb = valence[b.idx()], vc = valence[c.idx()], vd = valence[d.idx()];
    const int before = std::abs(va - target(a)) + std::abs(vb - target(b)) + std::abs(vc - target(c)) +
                       std::abs(vd - target(d));
    const int after = std::abs(va - 1 - target(a)) + std::abs(vb - 1 - target(b)) + std::abs(vc + 1 - target(c)) +
                      std::abs(vd + 1 - target(d));
    if (after >= before || va <= 3 || vb <= 3) return false;
    if (!m.is_flip_ok(e)) return false;
    // Geometry: faces (b, a, c) and (a, b, d) become (c, d, a)... checked by normals and angles.
    const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
    const Vec3 n0 = geom::triangle_normal(pb, pa, pc), n1 = geom::triangle_normal(pa, pb, pd);
    const Vec3 m0 = geom::triangle_normal(pc, pd, pa), m1 = geom::triangle_normal(pd, pc, pb);
    if (degenerate(pc, pd, pa) || degenerate(pd, pc, pb)) return false;
    const Vec3 avg = n0 + n1;
    if (OpenMesh::dot(m0, avg) <= 0 || OpenMesh::dot(m1, avg) <= 0) return false;
    const double bend_before = geom::angle_between(n0, n1), bend_after = geom::angle_between(m0, m1);
    if (bend_after > bend_before + geom::deg_to_rad(10)) return false;
    // Do not trade a fair pair for a much worse one (keeps the minimum angle up).
    const double q_before = std::min(geom::triangle_angles(pb, pa, pc).min(), geom::triangle_angles(pa, pb, pd).min());
    const double q_after = std::min(geom::triangle_angles(pc, pd, pa).min(), geom::triangle_angles(pd, pc, pb).min());
    return q_after >= 0.5 * q_before;
  };
  return flip_pass(m, wanted, [&](const EdgeQuad& q) {
    --valence[q.a.idx()], --valence[q.b.idx()], ++valence[q.c.idx()], ++valence[q.d.idx()];
  });
}

std::size_t flip_slivers(State& s) {
  Mesh& m = s.mesh;
  const double bad = geom::deg_to_rad(10.0);
  auto wanted = [&](EdgeHandle e) {
    if (m.status(e).deleted() || s.is_feature(e) || m.is_boundary(e) || s.locked(e)) return false;
    const auto [h, o, a, b, c, d] = edge_quad(m, e);
    const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
    // Delaunay test first (cheap, no trigonometry): the angles opposite the edge sum to more than
    // 180° exactly when their cotangents sum below zero.
    const Vec3 ca = pa - pc, cb = pb - pc, da = pa - pd, db = pb - pd;
    auto cot = [](const Vec3& u, const Vec3& v) {  // ±inf for a zero-area corner (0° or 180°)
      const double sn = OpenMesh::cross(u, v).norm(), cs = OpenMesh::dot(u, v);
      return sn > 0 ? cs / sn : (cs < 0 ? -INFINITY : INFINITY);
    };
    const double cot_sum = cot(ca, cb) + cot(da, db);
    if (!(cot_sum < 0)) return false;
    return flip_raises_min_angle(m, e, bad, 0.0);
  };
  return flip_pass(m, wanted, [](const EdgeQuad&) {});
}

}  // namespace meshprep::remesh_detail
