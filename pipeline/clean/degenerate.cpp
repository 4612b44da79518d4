// Degenerate-face repair after Botsch & Kobbelt, "A robust procedure to eliminate degenerate
// faces from triangle meshes" (VMV 2001): a needle (one edge much shorter than the others) is
// removed by collapsing that edge, a cap (one angle near 180 deg) by flipping the edge opposite
// the obtuse angle. Both keep the surface: a collapse moves a vertex by at most the short edge,
// a cap flip changes the surface by at most the cap's height. We try first the operation whose
// change is smaller, guard both (topology: is_collapse_ok / is_flip_ok; no neighbour normal
// turns over; a flip must raise the pair's smallest angle), and iterate until nothing changes.
// No repair may make the surface cross itself: needles of a CAD export run along cracks and thin
// blades narrower than the change a repair may make (the wheel part's needles lie beside a crack
// 0.008 to 0.08 wide, under a bound of 0.12), so after the passes the faces the repair changed are
// searched for crossings; the vertices of crossing faces are frozen (no repair touches them) and
// the repair runs again on the input, until it makes no crossing (at most kMaxAttempts times).
// Crossings between faces that both touch one of the input's own crossings count as the input's.
// The bound holds for the whole repair, not only for each operation: operations one after another
// can walk a vertex along a crack by many bounds (the wheel part: 0.55 with a bound of 0.12). So
// the changed faces are also measured against the input (points of each changed face to the
// input, points of each input face that changed to the repaired mesh), and the vertices of faces
// farther than the bound are frozen the same way.
#include "pipeline/clean/passes.h"

#include "pipeline/core/mesh_crossings.h"
#include "pipeline/core/reference_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace meshprep::clean_detail {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// Repairs of the whole mesh tried before the one that makes no crossing is taken (or the last).
constexpr int kMaxAttempts = 10;
// A collapse may turn a (non-degenerate) neighbour's normal by at most this much.
const double kCosMaxNormalTurn = std::cos(30.0 / kRadToDeg);

double angle_deg(const Vec3& u, const Vec3& v) { return std::atan2(OpenMesh::cross(u, v).norm(), OpenMesh::dot(u, v)) * kRadToDeg; }

double min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::min({angle_deg(b - a, c - a), angle_deg(c - b, a - b), angle_deg(a - c, b - c)});
}

// Halfedges of a face with their lengths; the angle opposite h[k] is at to_vertex(next(h[k])).
struct Shape {
  HalfedgeHandle h[3];
  double len[3];
  double min_angle = 0, area2 = 0;  // area2 = twice the area
};

Shape face_shape(const Mesh& mesh, FaceHandle f) {
  Shape s;
  HalfedgeHandle h = mesh.halfedge_handle(f);
  for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h)) {
    s.h[k] = h;
    s.len[k] = mesh.calc_edge_length(h);
  }
  const Vec3& a = mesh.point(mesh.from_vertex_handle(s.h[0]));
  const Vec3& b = mesh.point(mesh.to_vertex_handle(s.h[0]));
  const Vec3& c = mesh.point(mesh.to_vertex_handle(s.h[1]));
  s.area2 = OpenMesh::cross(b - a, c - a).norm();
  s.min_angle = min_angle_deg(a, b, c);
  return s;
}

bool is_degenerate(const Shape& s, double angle_deg_limit) {
  return s.area2 == 0 || std::min({s.len[0], s.len[1], s.len[2]}) == 0 || s.min_angle < angle_deg_limit;
}

class Repair {
 public:
  // frozen: one flag per vertex, vertices no repair may move or reconnect; touched (out, one
  // flag per vertex): the vertices whose faces a repair changed.
  Repair(Mesh& mesh, const CleanParams& params, double max_change, const std::vector<std::uint8_t>& frozen,
         std::vector<std::uint8_t>& touched)
      : mesh_(mesh), params_(params), max_change_(max_change), region_(region_property(mesh)), frozen_(frozen), touched_(touched),
        moved_(mesh.n_vertices(), 0.0) {}

  // One attempt on face f; true when the mesh changed.
  bool fix(FaceHandle f, DegenerateCounts& counts) {
    const Shape s = face_shape(mesh_, f);
    if (!is_degenerate(s, params_.degenerate_angle_deg)) return false;
    const int kmin = static_cast<int>(std::min_element(s.len, s.len + 3) - s.len);
    const int kmax = static_cast<int>(std::max_element(s.len, s.len + 3) - s.len);
    const double collapse_change = s.len[kmin];
    const double flip_change = s.len[kmax] > 0 ? s.area2 / s.len[kmax] : 0;  // cap height over the long edge
    auto collapse = [&] { return try_collapse(s.h[kmin], counts); };
    auto flip = [&] { return try_flip(s.h[kmax], s, counts); };
    return collapse_change <= flip_change ? (collapse() || flip()) : (flip() || collapse());
  }

 private:
  bool is_curve_edge(EdgeHandle e) const {
    if (mesh_.is_boundary(e)) return true;
    return mesh_.property(region_, mesh_.face_handle(mesh_.halfedge_handle(e, 0))) !=
           mesh_.property(region_, mesh_.face_handle(mesh_.halfedge_handle(e, 1)));
  }
  // Number of boundary or region-border edges at v: 0 = free, 2 = on a curve, else a corner.
  int curve_edges(VertexHandle v) const {
    int n = 0;
    for (auto e : mesh_.ve_range(v)) n += is_curve_edge(e);
    return n;
  }

  // Faces around `moved` (except those on the collapsing edge) keep their orientation when
  // `moved` goes to p.
  bool normals_kept(VertexHandle moved, HalfedgeHandle edge_he, const Vec3& p) const {
    const FaceHandle f0 = mesh_.face_handle(edge_he), f1 = mesh_.opposite_face_handle(edge_he);
    for (auto h : mesh_.voh_range(moved)) {
      const FaceHandle f = mesh_.face_handle(h);
      if (!f.is_valid() || f == f0 || f == f1) continue;
      const Vec3& b = mesh_.point(mesh_.to_vertex_handle(h));
      const Vec3& c = mesh_.point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
      const Vec3& a = mesh_.point(moved);
      const Vec3 n0 = OpenMesh::cross(b - a, c - a), n1 = OpenMesh::cross(b - p, c - p);
      const double l0 = n0.norm(), l1 = n1.norm();
      if (l0 <= 1e-12 * ((b - a).sqrnorm() + (c - a).sqrnorm())) continue;  // degenerate: no normal to keep
      if (l1 == 0 || OpenMesh::dot(n0, n1) < kCosMaxNormalTurn * l0 * l1) return false;
    }
    return true;
  }

  // How far p is from the planes of the (non-degenerate) faces around v: the surface change when
  // v moves to p. Flat neighbourhoods give 0 whatever the edge length.
  double plane_distance(VertexHandle v, const Vec3& p) const {
    double d = 0;
    for (auto f : mesh_.vf_range(v)) {
      const Shape s = face_shape(mesh_, f);
      if (is_degenerate(s, params_.degenerate_angle_deg)) continue;
      const Vec3& a = mesh_.point(mesh_.from_vertex_handle(s.h[0]));
      const Vec3& b = mesh_.point(mesh_.to_vertex_handle(s.h[0]));
      const Vec3& c = mesh_.point(mesh_.to_vertex_handle(s.h[1]));
      const Vec3 nf = OpenMesh::cross(b - a, c - a);
      d = std::max(d, std::abs(OpenMesh::dot(p - a, nf)) / nf.norm());
    }
    return d;
  }

  bool frozen(VertexHandle v) const { return frozen_[static_cast<std::size_t>(v.idx())] != 0; }
  double moved(VertexHandle v) const { return moved_[static_cast<std::size_t>(v.idx())]; }
  void touch(VertexHandle v) { touched_[static_cast<std::size_t>(v.idx())] = 1; }

  bool try_collapse(HalfedgeHandle h, DegenerateCounts& counts) {
    const VertexHandle a = mesh_.from_vertex_handle(h), b = mesh_.to_vertex_handle(h);
    if (frozen(a) || frozen(b)) return false;
    const int ca = curve_edges(a), cb = curve_edges(b);
    Vec3 p;
    if (ca == 0 && cb == 0) {
      p = 0.5 * (mesh_.point(a) + mesh_.point(b));
    } else if (ca == 0 || cb == 0) {
      if (cb == 0) h = mesh_.opposite_halfedge_handle(h);  // the free vertex goes into the fixed one
      p = mesh_.point(mesh_.to_vertex_handle(h));
    } else {
      // Both on a boundary or region border: only along that curve, never moving a corner.
      if (!is_curve_edge(mesh_.edge_handle(h))) return false;
      const bool corner_a = ca != 2, corner_b = cb != 2;
      if (corner_a && corner_b) return false;
      if (corner_a) h = mesh_.opposite_halfedge_handle(h);
      p = mesh_.point(mesh_.to_vertex_handle(h));
    }
    const bool midpoint = ca == 0 && cb == 0;
    for (int attempt = 0; attempt < (midpoint ? 2 : 1); ++attempt, h = mesh_.opposite_halfedge_handle(h)) {
      if (!mesh_.is_collapse_ok(h)) continue;
      const VertexHandle from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
      const double change = std::min(std::max(plane_distance(from, p), midpoint ? plane_distance(to, p) : 0.0), mesh_.calc_edge_length(h));
      // The changes at a place add up: the surface around `to` may be this far from the input.
      const double total = std::max(moved(from), moved(to)) + change;
      if (total > max_change_) continue;
      if (!normals_kept(from, h, p) || (midpoint && !normals_kept(to, h, p))) continue;
      const std::size_t faces = mesh_.face_handle(h).is_valid() + mesh_.opposite_face_handle(h).is_valid();
      touch(to);  // the faces around it after the collapse are the ones that changed
      mesh_.collapse(h);
      mesh_.set_point(to, p);
      moved_[static_cast<std::size_t>(to.idx())] = total;
      counts.faces_removed += faces;
      ++counts.collapses;
      return true;
    }
    return false;
  }

  bool try_flip(HalfedgeHandle h, const Shape& s, DegenerateCounts& counts) {
    const EdgeHandle e = mesh_.edge_handle(h);
    if (is_curve_edge(e) || !mesh_.is_flip_ok(e)) return false;
    const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
    const Vec3& a = mesh_.point(mesh_.from_vertex_handle(h));
    const Vec3& b = mesh_.point(mesh_.to_vertex_handle(h));
    const Vec3& c = mesh_.point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
    const Vec3& d = mesh_.point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o)));
    const VertexHandle quad[4] = {mesh_.from_vertex_handle(h), mesh_.to_vertex_handle(h), mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)),
                                  mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o))};
    for (const VertexHandle v : quad)
      if (frozen(v)) return false;
    // The flip moves the surface by the distance of c from the neighbour's plane (a,b,d), which
    // is at most the cap height; coplanar pairs flip freely.
    const Vec3 ng = OpenMesh::cross(a - b, d - b);
    const double cap_height = s.len[0] + s.len[1] + s.len[2] > 0 ? s.area2 / std::max({s.len[0], s.len[1], s.len[2]}) : 0;
    const double change = ng.sqrnorm() > 0 ? std::abs(OpenMesh::dot(c - a, ng)) / ng.norm() : cap_height;
    double total = std::min(change, cap_height);
    for (const VertexHandle v : quad) total = std::max(total, moved(v) + std::min(change, cap_height));
    if (total > max_change_) return false;
    // Before: (a,b,c) and (b,a,d); after: (a,d,c) and (d,b,c).
    const double old_min = std::min(s.min_angle, min_angle_deg(b, a, d));
    const double new_min = std::min(min_angle_deg(a, d, c), min_angle_deg(d, b, c));
    if (!(new_min > old_min)) return false;
    const Vec3 n1 = OpenMesh::cross(d - a, c - a), n2 = OpenMesh::cross(b - d, c - d);
    const Vec3 ref = ng.sqrnorm() > 0 ? ng : n1;
    if (OpenMesh::dot(n1, ref) <= 0 || OpenMesh::dot(n2, ref) <= 0) return false;
    for (const VertexHandle v : quad) {
      touch(v);
      moved_[static_cast<std::size_t>(v.idx())] = total;
    }
    mesh_.flip(e);
    ++counts.flips;
    return true;
  }

  Mesh& mesh_;
  const CleanParams& params_;
  double max_change_;
  OpenMesh::FPropHandleT<int> region_;
  const std::vector<std::uint8_t>& frozen_;
  std::vector<std::uint8_t>& touched_;
  // Per vertex: the sum of the changes of the repairs that made its faces (a bound on how far
  // they are from the input), so that repairs one after another stay within max_change together.
  std::vector<double> moved_;
};

// The passes of one attempt (until a pass changes nothing).
void run_passes(Mesh& mesh, Repair& repair, const CleanParams& params, DegenerateCounts& counts, Context& ctx) {
  for (int pass = 0; pass < params.degenerate_max_passes; ++pass) {
    ctx.check_cancel();
    std::size_t changed = 0;
    for (std::size_t i = 0; i < mesh.n_faces(); ++i) {
      const FaceHandle f(static_cast<int>(i));
      if (!mesh.status(f).deleted() && repair.fix(f, counts)) ++changed;
    }
    if (changed == 0) break;
  }
}

// Corners, edge midpoints, the centroid and the points halfway between it and the corners.
template <class Fn>
void for_face_points(const Mesh& mesh, FaceHandle f, Fn&& fn) {
  Vec3 p[3];
  int k = 0;
  for (auto v : mesh.fv_range(f)) p[k++] = mesh.point(v);
  const Vec3 c = (p[0] + p[1] + p[2]) / 3.0;
  for (int i = 0; i < 3; ++i) {
    fn(p[i]);
    fn(0.5 * (p[i] + p[(i + 1) % 3]));
    fn(0.5 * (p[i] + c));
  }
  fn(c);
}

// The largest distance of a point of f from `to`, searched no farther than limit (beyond it: limit·2).
double face_distance(const Mesh& mesh, FaceHandle f, const ReferenceSurface& to, double limit) {
  double d = 0;
  for_face_points(mesh, f, [&](const Vec3& x) {
    const ClosestPoint cp = to.closest_point(x, 2 * limit);
    d = std::max(d, cp.found ? cp.distance : 2 * limit);
  });
  return d;
}

// Faces of the repaired mesh farther than max_change from the input, and faces of the input
// that changed (deleted, or around a touched vertex) farther than that from the repaired mesh.
// Returns the largest distance measured (at most 2·max_change).
double faces_beyond_bound(const Mesh& input, const ReferenceSurface& input_surface, const Mesh& mesh,
                          const std::vector<std::uint8_t>& changed, const std::vector<std::uint8_t>& touched,
                          double max_change, std::vector<FaceHandle>& out_far, std::vector<FaceHandle>& in_far) {
  const ReferenceSurface repaired(mesh);
  double worst = 0;
  for (auto f : mesh.faces()) {
    if (!changed[static_cast<std::size_t>(f.idx())]) continue;
    const double d = face_distance(mesh, f, input_surface, max_change);
    worst = std::max(worst, d);
    if (d > max_change) out_far.push_back(f);
  }
  for (auto f : input.faces()) {
    bool gone = mesh.status(f).deleted();
    for (auto v : input.fv_range(f)) gone = gone || touched[static_cast<std::size_t>(v.idx())];
    if (!gone) continue;
    const double d = face_distance(input, f, repaired, max_change);
    worst = std::max(worst, d);
    if (d > max_change) in_far.push_back(f);
  }
  return worst;
}

}  // namespace

std::size_t count_degenerate_faces(const Mesh& mesh, double angle_deg_limit) {
  std::size_t n = 0;
  for (auto f : mesh.faces()) n += is_degenerate(face_shape(mesh, f), angle_deg_limit);
  return n;
}

DegenerateCounts remove_degenerate_faces(Mesh& mesh, const CleanParams& params, double max_change, Context& ctx) {
  DegenerateCounts counts;
  counts.found = count_degenerate_faces(mesh, params.degenerate_angle_deg);
  if (counts.found > 0) {
    const Mesh input = mesh;  // vertex handles stay valid: nothing is compacted until the end
    std::vector<std::uint8_t> frozen(mesh.n_vertices(), 0), touched(mesh.n_vertices(), 0), changed(mesh.n_faces(), 0);
    // Where the input crosses itself already (a broken print, a dirty export), a crossing after
    // the repair between two faces that both touch such a place is the input's, not the repair's
    // (searched on the input only once a repair's faces cross something).
    std::vector<std::uint8_t> crossed_in;
    std::unique_ptr<ReferenceSurface> input_surface;  // built once a repair changed something
    std::size_t frozen_vertices = 0, undone = 0, frozen_for_distance = 0;
    for (int attempt = 0;; ++attempt) {
      DegenerateCounts c;
      c.found = counts.found;
      std::fill(touched.begin(), touched.end(), 0);
      Repair repair(mesh, params, max_change, frozen, touched);
      run_passes(mesh, repair, params, c, ctx);
      counts = c;
      counts.frozen_vertices = frozen_vertices;
      counts.attempts_undone = undone;
      // The faces the repair changed: those around a touched vertex (a collapse's fan, a flip's quad).
      std::fill(changed.begin(), changed.end(), 0);
      for (auto f : mesh.faces())
        for (auto v : mesh.fv_range(f)) changed[static_cast<std::size_t>(f.idx())] |= touched[static_cast<std::size_t>(v.idx())];
      const MeshCrossings x = find_mesh_crossings(mesh, &changed, ctx.cancel_flag());
      ctx.check_cancel();
      if (x.pairs > 0 && crossed_in.empty()) {
        crossed_in.assign(input.n_vertices(), 0);
        for (const FaceHandle f : find_mesh_crossings(input, nullptr, ctx.cancel_flag()).faces)
          for (auto v : input.fv_range(f)) crossed_in[static_cast<std::size_t>(v.idx())] = 1;
        ctx.check_cancel();
      }
      const std::vector<FaceHandle> made =
          new_crossing_faces(mesh, x, [&](VertexHandle v) { return crossed_in[static_cast<std::size_t>(v.idx())] != 0; });
      counts.crossings_made = made.size() / 2;
      std::vector<FaceHandle> out_far, in_far;
      if (c.collapses + c.flips > 0) {
        if (!input_surface) input_surface = std::make_unique<ReferenceSurface>(input);
        counts.max_distance = faces_beyond_bound(input, *input_surface, mesh, changed, touched, max_change, out_far, in_far);
        ctx.check_cancel();
      }
      counts.faces_beyond_bound = out_far.size() + in_far.size();
      counts.frozen_for_distance = frozen_for_distance;
      if ((made.empty() && out_far.empty() && in_far.empty()) || attempt + 1 == kMaxAttempts) break;
      auto freeze = [&](VertexHandle v) {
        frozen_vertices += !frozen[static_cast<std::size_t>(v.idx())];
        frozen[static_cast<std::size_t>(v.idx())] = 1;
      };
      for (const FaceHandle f : made)
        for (auto v : mesh.fv_range(f)) freeze(v);
      // Past the bound: the corners a collapse moved or removed (those of a flip when none did).
      const std::size_t before_far = frozen_vertices;
      for (std::vector<FaceHandle>* faces : {&out_far, &in_far}) {
        const Mesh& m = faces == &out_far ? mesh : input;
        for (const FaceHandle f : *faces) {
          bool moved = false;
          for (auto v : m.fv_range(f))
            if (mesh.status(v).deleted() || mesh.point(v) != input.point(v)) moved = true, freeze(v);
          if (!moved)
            for (auto v : m.fv_range(f)) freeze(v);
        }
      }
      frozen_for_distance += frozen_vertices - before_far;
      mesh = input;
      ++undone;
    }
  }
  counts.remaining = count_degenerate_faces(mesh, params.degenerate_angle_deg);
  return counts;
}

}  // namespace meshprep::clean_detail
