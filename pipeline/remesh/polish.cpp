// Final angle polish of the remesh stage: the Botsch-Kobbelt rounds leave a few triangles under
// the quality target next to feature lines (a smooth vertex pulled close to a line by the
// area-weighted relaxation, a skewed pair across a narrow strip). Each polish round visits only
// the faces whose smallest angle is under the target and that touch no corner or line end
// (corners may force small angles): an edge of such a face is flipped when that raises the
// smaller of the pair's minimum angles (never a feature or boundary edge, no fold, valence kept
// >= 3), and a smooth vertex of it moves to the angle-optimal point of its fan (the mean of the
// apexes of equilateral triangles over its link edges, in its tangent plane), projected to the
// reference, when that leaves fewer of its fan's faces under the target without lowering the
// fan's smallest angle (or as many with a larger smallest angle), turning no face by 30° or
// more; a line vertex slides along its line under the same rule (a short 1-D search, projected
// to the input's polyline).
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/remesh/detail.h"

#include <cmath>
#include <vector>

namespace meshprep::remesh_detail {

namespace {

double min_angle(const Vec3& a, const Vec3& b, const Vec3& c) { return geom::triangle_angles(a, b, c).min(); }

bool touches_fixed(const State& s, FaceHandle f) {
  for (auto v : s.mesh.fv_range(f))
    if (s.fixed(v)) return true;
  return false;
}

// Flip e when it raises the pair's smallest angle (and breaks nothing).
bool flip_if_better(State& s, EdgeHandle e) {
  if (s.is_feature(e) || s.mesh.is_boundary(e) || s.locked(e) || !flip_raises_min_angle(s.mesh, e, INFINITY, 1e-9)) return false;
  s.mesh.flip(e);
  return true;
}

// v's fan with v at p: its smallest angle and how many of its faces are under the target;
// invalid when a face would turn by 30° or more.
struct Fan {
  double min = -1;
  int under = 0;
  bool valid() const { return min >= 0; }
  // Fewer faces under the target without a smaller minimum, or as many with a larger minimum.
  bool better_than(const Fan& o) const {
    if (!valid()) return false;
    if (under < o.under) return min >= o.min - 1e-12;
    return under == o.under && min > o.min + 1e-9;
  }
};

Fan fan_quality(const Mesh& m, VertexHandle v, const Vec3& p, double target) {
  const double cos_turn = std::cos(geom::deg_to_rad(30));
  Fan fan;
  fan.min = M_PI;
  for (auto oh : m.voh_range(v)) {
    if (!m.face_handle(oh).is_valid()) continue;
    const Vec3 b = m.point(m.to_vertex_handle(oh)), c = m.point(m.to_vertex_handle(m.next_halfedge_handle(oh)));
    const Vec3 before = geom::triangle_normal(m.point(v), b, c), after = geom::triangle_normal(p, b, c);
    if (!(OpenMesh::dot(before, after) > cos_turn)) return Fan{};
    const double a = min_angle(p, b, c);
    fan.min = std::min(fan.min, a);
    fan.under += a < target;
  }
  return fan;
}

bool move_if_better(State& s, VertexHandle v, double target) {
  Mesh& m = s.mesh;
  if (s.cls(v) != VertexClass::Smooth || m.is_boundary(v)) return false;
  const Vec3 p = m.point(v);
  Vec3 normal(0, 0, 0), apex(0, 0, 0);
  int k = 0;
  for (auto oh : m.voh_range(v)) {
    const Vec3 b = m.point(m.to_vertex_handle(oh)), c = m.point(m.to_vertex_handle(m.next_halfedge_handle(oh)));
    normal += geom::triangle_normal_unnormalized(p, b, c);
  }
  const double nl = normal.norm();
  if (!(nl > 0)) return false;
  normal /= nl;
  for (auto oh : m.voh_range(v)) {
    // Apex of the equilateral triangle over link edge (b, c), on v's side, in the tangent plane.
    const Vec3 b = m.point(m.to_vertex_handle(oh)), c = m.point(m.to_vertex_handle(m.next_halfedge_handle(oh)));
    const Vec3 bc = c - b;
    Vec3 side = OpenMesh::cross(normal, bc);  // points into the fan for a counter-clockwise link
    const double sl = side.norm();
    if (!(sl > 0)) return false;
    apex += 0.5 * (b + c) + (std::sqrt(3.0) / 2.0 * bc.norm() / sl) * side;
    ++k;
  }
  if (k < 3) return false;
  apex /= double(k);
  Vec3 q = apex - OpenMesh::dot(apex - p, normal) * normal;
  std::uint32_t hint = m.property(s.hint_face, v);
  if (s.params.project && s.ref) {
    const ClosestPoint cp = s.walk.closest_point_facing(q, hint, normal, 0.5);
    if (!cp.found) return false;  // found: a face within 60° of the normal
    q = cp.point;
    hint = cp.face;
  }
  if (!fan_quality(m, v, q, target).better_than(fan_quality(m, v, p, target))) return false;
  m.set_point(v, q);
  m.property(s.hint_face, v) = hint;
  return true;
}

// A line vertex slides along its line: a 1-D search over shifts of ±1/8, ±1/4 and ±3/8 of its
// shorter line edge, each projected to the input's polyline; the best fan wins.
bool slide_if_better(State& s, VertexHandle v, double target) {
  Mesh& m = s.mesh;
  const int seg0 = m.property(s.hint_segment, v);
  if (s.cls(v) != VertexClass::Line || seg0 < 0 || !s.params.project) return false;
  Vec3 ends[2];
  int k = 0;
  for (auto oh : m.voh_range(v))
    if (s.is_feature(m.edge_handle(oh)) && k < 2) ends[k++] = m.point(m.to_vertex_handle(oh));
  if (k != 2) return false;
  const Vec3 p = m.point(v);
  const double reach = std::min((ends[0] - p).norm(), (ends[1] - p).norm());
  Vec3 dir = ends[1] - ends[0];
  if (!(reach > 0) || !(dir.norm() > 0)) return false;
  dir.normalize();
  Fan best = fan_quality(m, v, p, target);
  Vec3 best_q = p;
  int best_seg = seg0;
  for (const double f : {-0.375, -0.25, -0.125, 0.125, 0.25, 0.375}) {
    int seg = seg0;
    const Vec3 q = s.segments.project(p + f * reach * dir, seg);
    const Fan fan = fan_quality(m, v, q, target);
    if (fan.better_than(best)) best = fan, best_q = q, best_seg = seg;
  }
  if (best_q == p) return false;
  m.set_point(v, best_q);
  m.property(s.hint_segment, v) = best_seg;
  return true;
}

}  // namespace

std::size_t polish_angles(State& s, double target_deg, int rounds) {
  Mesh& m = s.mesh;
  const double target = geom::deg_to_rad(target_deg);
  auto is_bad = [&](FaceHandle f) {
    if (m.status(f).deleted()) return false;
    auto h = m.halfedge_handle(f);
    const Vec3 a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h)),
               c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    return min_angle(a, b, c) < target && !touches_fixed(s, f) && !s.locked(f);
  };
  // Round 0 scans every face (in parallel); later rounds only the faces around what changed.
  std::vector<std::uint8_t> flag(m.n_faces(), 0);
  parallel_for_each_index(m.n_faces(), [&](std::size_t i) { flag[i] = is_bad(FaceHandle(static_cast<int>(i))); });
  std::vector<FaceHandle> bad;
  for (std::size_t i = 0; i < flag.size(); ++i)
    if (flag[i]) bad.emplace_back(static_cast<int>(i));
  std::vector<VertexHandle> touched;
  std::size_t done = 0;
  for (int round = 0; round < rounds && !bad.empty(); ++round) {
    touched.clear();
    for (const FaceHandle f : bad) {
      if (!is_bad(f)) continue;  // fixed by an earlier operation of this round
      EdgeHandle edges[3];
      int k = 0;
      for (auto e : m.fe_range(f)) edges[k++] = e;
      bool flipped = false;
      for (const EdgeHandle e : edges) {
        if (!flip_if_better(s, e)) continue;
        for (int side = 0; side < 2; ++side)
          for (auto v : m.fv_range(m.face_handle(m.halfedge_handle(e, side)))) touched.push_back(v);
        flipped = true;
        break;  // f is gone: its vertices are visited through the faces still listed
      }
      if (flipped) continue;
      VertexHandle vs[3];
      k = 0;
      for (auto v : m.fv_range(f)) vs[k++] = v;
      for (const VertexHandle v : vs)
        if (!s.locked(v) && (move_if_better(s, v, target) || slide_if_better(s, v, target))) touched.push_back(v);
    }
    done += touched.size();
    bad.clear();
    for (const VertexHandle v : touched)
      for (auto f : m.vf_range(v))
        if (flag[std::size_t(f.idx())] != 2 && is_bad(f)) flag[std::size_t(f.idx())] = 2, bad.push_back(f);
    for (const FaceHandle f : bad) flag[std::size_t(f.idx())] = 0;
  }
  return done;
}

}  // namespace meshprep::remesh_detail
