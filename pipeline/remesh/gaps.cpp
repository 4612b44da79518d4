// Narrow strips between feature lines (remesh stage). CAD parts carry chamfers and fillet
// run-outs far narrower than the target edge length: two dihedral feature lines a gap g apart,
// with one row of triangles between them. Kept as two lines, every remeshed triangle across the
// strip has a smallest angle of about atan(2g / L), so a 0.1 mm chamfer at L = 1.2 mm gives 7°
// slivers, and a tapering fillet gives needles down to a fraction of a degree. Where the gap is
// under feature_gap_ratio × the local size, the weaker line of the pair (smaller dihedral angle;
// the larger line id on a tie) is released: its edges stop being features, so the ordinary
// collapses fold the strip onto the stronger line, which then carries the whole crease. Only
// near-parallel pairs count (within 30°), so two lines meeting at a corner are never released;
// boundaries and region borders are never released. The surface moves by at most the gap.
// Likewise two fixed vertices (corners, line ends) closer than feature_gap_ratio × the size —
// the ends of a fillet's tessellated run-out, a line stopping next to a corner — pin a sliver
// between them that no collapse or move can remove: the weaker one (a line end before a corner,
// then fewer feature edges) is merged into the other when that folds and flips nothing.
#include "pipeline/core/geometry.h"
#include "pipeline/remesh/detail.h"

#include <array>
#include <cmath>
#include <map>
#include <limits>
#include <vector>

namespace meshprep::remesh_detail {

namespace {

constexpr double kParallelCos = 0.8660254037844386;  // cos 30°: lines closer to parallel than this pair up
constexpr double kAcrossCos = 0.5;                    // the gap is measured within 60° of across the line

// Labels of the feature lines: connected feature edges joined at Line vertices (a corner or a
// line end starts a new line), -1 for other edges. `features`: the feature edges, by index.
std::vector<int> label_lines(const State& s, const std::vector<EdgeHandle>& features) {
  const Mesh& m = s.mesh;
  std::vector<int> label(m.n_edges(), -1);
  std::vector<EdgeHandle> stack;
  int next = 0;
  for (const EdgeHandle e0 : features) {
    if (label[e0.idx()] >= 0) continue;
    label[e0.idx()] = next;
    stack.assign(1, e0);
    while (!stack.empty()) {
      const EdgeHandle e = stack.back();
      stack.pop_back();
      const HalfedgeHandle h = m.halfedge_handle(e, 0);
      for (const VertexHandle v : {m.from_vertex_handle(h), m.to_vertex_handle(h)}) {
        if (s.cls(v) != VertexClass::Line) continue;
        for (auto oh : m.voh_range(v)) {
          const EdgeHandle g = m.edge_handle(oh);
          if (s.is_feature(g) && label[g.idx()] < 0) label[g.idx()] = next, stack.push_back(g);
        }
      }
    }
    ++next;
  }
  return label;
}

// The vertex's class after its feature edges changed: by classify_vertex, except that a vertex
// that was fixed stays fixed (it has no polyline segment to slide on).
void reclassify(State& s, VertexHandle v, double cos_corner) {
  const VertexClass c = classify_vertex(s, v, cos_corner);
  if (!(c == VertexClass::Line && s.cls(v) != VertexClass::Line)) s.mesh.property(s.vclass, v) = std::uint8_t(c);
}

int feature_valence(const State& s, VertexHandle v) {
  int n = 0;
  for (auto e : s.mesh.ve_range(v)) n += s.is_feature(e);
  return n;
}

double dihedral(const Mesh& m, EdgeHandle e) {
  const HalfedgeHandle h = m.halfedge_handle(e, 0), o = m.halfedge_handle(e, 1);
  auto normal = [&](HalfedgeHandle x) {
    const VertexHandle a = m.from_vertex_handle(x), b = m.to_vertex_handle(x),
                       c = m.to_vertex_handle(m.next_halfedge_handle(x));
    return geom::triangle_normal(m.point(a), m.point(b), m.point(c));
  };
  return geom::angle_between(normal(h), normal(o));
}

// A dihedral feature may be released; boundaries and region borders stay features.
bool releasable(const State& s, EdgeHandle e) {
  const Mesh& m = s.mesh;
  if (m.is_boundary(e)) return false;
  const FaceHandle f0 = m.face_handle(m.halfedge_handle(e, 0)), f1 = m.face_handle(m.halfedge_handle(e, 1));
  return !s.region.is_valid() || m.property(s.region, f0) == m.property(s.region, f1);
}

}  // namespace

VertexClass classify_vertex(const State& s, VertexHandle v, double cos_corner) {
  const Mesh& m = s.mesh;
  int count = 0;
  Vec3 dirs[2];
  for (auto h : m.voh_range(v)) {
    if (!s.is_feature(m.edge_handle(h))) continue;
    if (count < 2) dirs[count] = (m.point(m.to_vertex_handle(h)) - m.point(v)).normalized();
    ++count;
  }
  if (count == 0) return VertexClass::Smooth;
  if (count == 1) return VertexClass::LineEnd;
  if (count >= 3) return VertexClass::Corner;
  return -OpenMesh::dot(dirs[0], dirs[1]) < cos_corner ? VertexClass::Corner : VertexClass::Line;
}

StripResult resolve_narrow_strips(State& s, double ratio, double corner_angle_deg, double floor_size) {
  Mesh& m = s.mesh;
  StripResult out;
  if (!(ratio > 0)) return out;
  // Runs after every split round: a mesh without features costs one pass over its edges.
  std::vector<EdgeHandle> features;
  for (auto e : m.edges())
    if (s.is_feature(e)) features.push_back(e);
  if (features.empty()) return out;
  const std::vector<int> label = label_lines(s, features);
  std::vector<double> angle(m.n_edges(), 0);
  for (const EdgeHandle e : features)
    if (!m.is_boundary(e)) angle[e.idx()] = dihedral(m, e);

  // The nearest near-parallel feature edge of another line across from x (among the edges of x
  // and of its two rings; ring-1 vertices are visited more than once, which is only slower):
  // distance and edge.
  struct Near {
    double d = std::numeric_limits<double>::infinity();
    EdgeHandle e;
  };
  auto nearest_other = [&](VertexHandle x, int own, const Vec3& dir) {
    Near best;
    auto consider = [&](VertexHandle y) {
      for (auto oh : m.voh_range(y)) {
        const EdgeHandle g = m.edge_handle(oh);
        if (label[g.idx()] < 0 || label[g.idx()] == own) continue;
        const Vec3 a = m.point(m.from_vertex_handle(oh)), b = m.point(m.to_vertex_handle(oh));
        const Vec3 gd = b - a;
        const double gl = gd.norm();
        if (!(gl > 0) || std::abs(OpenMesh::dot(gd / gl, dir)) < kParallelCos) continue;
        const Vec3 across = geom::closest_point_on_segment(m.point(x), a, b) - m.point(x);
        const double d = across.norm();
        if (d > 0 && std::abs(OpenMesh::dot(across / d, dir)) > kAcrossCos) continue;  // across, not along
        if (d < best.d) best = {d, g};
      }
    };
    consider(x);
    for (auto y : m.vv_range(x)) {
      consider(y);
      for (auto z : m.vv_range(y))
        if (z != x) consider(z);  // ring 2: a strip with a row of smooth vertices inside
    }
    return best;
  };

  // Strip edges: both endpoints closer than their size to the same other line. Narrow ones (both
  // under ratio × size) are candidates for release; each pair of lines releases the narrow edges
  // of its weaker line (smaller length-weighted mean dihedral angle over its narrow edges; the
  // larger label on a tie), one decision per pair, so a strip never alternates between sides.
  struct StripEdge {
    EdgeHandle e;
    VertexHandle u, w;
    double gap_u, gap_w;
    int own, other;
    bool narrow;
  };
  struct Side {
    double angle_length = 0, length = 0;
    double mean() const { return length > 0 ? angle_length / length : INFINITY; }
  };
  std::vector<StripEdge> strips;
  std::map<std::pair<int, int>, std::array<Side, 2>> pairs;  // (lower label, higher label) -> sides
  for (const EdgeHandle e : features) {
    const int own = label[e.idx()];
    if (!releasable(s, e)) continue;
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    const VertexHandle u = m.from_vertex_handle(h), w = m.to_vertex_handle(h);
    Vec3 dir = m.point(w) - m.point(u);
    const double len = dir.norm();
    if (!(len > 0)) continue;
    dir /= len;
    const Near nu = nearest_other(u, own, dir), nw = nearest_other(w, own, dir);
    const double su = m.property(s.size, u), sw = m.property(s.size, w);
    if (!(nu.d < su && nw.d < sw) || label[nu.e.idx()] != label[nw.e.idx()]) continue;
    const int other = label[nu.e.idx()];
    const bool narrow = nu.d < ratio * su && nw.d < ratio * sw;
    strips.push_back({e, u, w, nu.d, nw.d, own, other, narrow});
    if (!narrow) continue;
    Side& side = pairs[std::minmax(own, other)][own < other ? 0 : 1];
    side.angle_length += angle[e.idx()] * len;
    side.length += len;
  }
  std::vector<EdgeHandle> release;
  for (const StripEdge& st : strips) {
    if (st.narrow) {  // release it when its line is the weaker of the pair; the stronger side stays
      const auto key = std::minmax(st.own, st.other);
      const std::array<Side, 2>& sides = pairs.at(key);
      if ((sides[0].mean() < sides[1].mean() ? key.first : key.second) == st.own) release.push_back(st.e);
      continue;
    }
    // Where a strip is wider than ratio × size, sizes of 1.5 × the gap keep the triangles across
    // it about 45° ones (never under the floor); endpoints in a narrow part are left to the release.
    for (const auto& [x, gap] : {std::pair{st.u, st.gap_u}, std::pair{st.w, st.gap_w}}) {
      double& size = m.property(s.size, x);
      const double cap = std::max(1.5 * gap, floor_size);
      if (gap >= ratio * size && cap < size) size = cap, ++out.capped_vertices;
    }
  }
  out.released_edges = release.size();
  for (const EdgeHandle e : release) m.property(s.feature, e) = false;
  if (s.line.is_valid())
    for (const EdgeHandle e : release) m.property(s.line, e) = -1;
  const double cos_corner = std::cos(geom::deg_to_rad(corner_angle_deg));
  for (const EdgeHandle e : release) {
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    for (const VertexHandle v : {m.from_vertex_handle(h), m.to_vertex_handle(h)}) reclassify(s, v, cos_corner);
  }
  return out;
}

namespace {

// Whether v0 may be merged into v1 (v1 keeps its position): the link condition, no vanishing
// triangle's far vertex left with valence < 3, and v0's surviving fan valid (surviving_fan_ok).
bool merge_ok(Mesh& m, HalfedgeHandle h) {  // non-const: OpenMesh's is_collapse_ok marks vertices
  const VertexHandle v0 = m.from_vertex_handle(h);
  if (m.is_boundary(v0) && !m.is_boundary(m.edge_handle(h))) return false;
  if (!m.is_collapse_ok(h)) return false;
  for (const HalfedgeHandle side : {h, m.opposite_halfedge_handle(h)})
    if (m.face_handle(side).is_valid() && m.valence(m.to_vertex_handle(m.next_halfedge_handle(side))) <= 3) return false;
  return surviving_fan_ok(m, h);
}

}  // namespace

std::size_t merge_close_fixed_vertices(State& s, double ratio, double corner_angle_deg) {
  Mesh& m = s.mesh;
  if (!(ratio > 0)) return 0;
  const double cos_corner = std::cos(geom::deg_to_rad(corner_angle_deg));
  std::size_t done = 0;
  const std::size_t ne = m.n_edges();
  for (std::size_t i = 0; i < ne; ++i) {
    const EdgeHandle e(static_cast<int>(i));
    if (m.status(e).deleted()) continue;
    const HalfedgeHandle h0 = m.halfedge_handle(e, 0);
    const VertexHandle a = m.from_vertex_handle(h0), b = m.to_vertex_handle(h0);
    if (!s.fixed(a) || !s.fixed(b) || s.locked(a) || s.locked(b)) continue;
    const double len = (m.point(a) - m.point(b)).norm();
    if (!(len < ratio * std::min(m.property(s.size, a), m.property(s.size, b)))) continue;
    // Remove the weaker: a line end before a corner, then the one with fewer feature edges.
    auto strength = [&](VertexHandle v) { return 1000 * int(s.cls(v) == VertexClass::Corner) + feature_valence(s, v); };
    const HalfedgeHandle first = strength(a) <= strength(b) ? h0 : m.opposite_halfedge_handle(h0);
    HalfedgeHandle h;
    if (merge_ok(m, first)) h = first;
    else if (merge_ok(m, m.opposite_halfedge_handle(first))) h = m.opposite_halfedge_handle(first);
    else continue;
    const VertexHandle keep = m.to_vertex_handle(h);
    VertexHandle opp[2];
    collapse_keeping_features(s, h, opp);
    reclassify(s, keep, cos_corner);
    ++done;
  }
  return done;
}

}  // namespace meshprep::remesh_detail
