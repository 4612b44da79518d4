// Internals of the remesh stage shared by its files: the working state (property handles, the
// reference and the input's feature polylines for projection) and the phases.
#pragma once

#include "pipeline/core/geometry.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/remesh.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace meshprep::remesh_detail {

// The input's feature edges as segments, linked along their lines: next[s][k] is the segment
// continuing s beyond endpoint k (-1 at a corner, a line end or a branching vertex). A vertex on a
// line walks along these links to its closest segment, so it never jumps to another line.
struct FeatureSegments {
  std::vector<std::array<Vec3, 2>> ends;
  std::vector<std::array<int, 2>> next;
  std::size_t size() const { return ends.size(); }
  // Closest point to p on the line through segment `seg`, walking from it; updates seg.
  Vec3 project(const Vec3& p, int& seg) const;
  // Closest segment to p among all whose direction is within ~8° of `dir` (brute force, rare).
  int find(const Vec3& p, const Vec3& dir) const;
};

// Closest points on the reference by a local walk from the face a vertex projected to last time
// (remesh_project.cpp): over the faces around the current face's corners (a vertex -> faces
// table of the reference), downhill in distance, ties by the preferred normal.
struct ReferenceWalk {
  static constexpr int kMaxSteps = 64;
  // walk_only: the walk's answer is taken without Embree when it converged and its distance is
  // within this share of its face's smallest altitude (then it is Embree's answer unless the
  // reference comes back within that distance). Walk + Embree always (walk_only false) is exact
  // but cost more than Embree from the stale hint alone on the 1M torus (relax 8.5 vs 6.4 s CPU).
  static constexpr double kCertificate = 0.05;
  const ReferenceSurface* ref = nullptr;
  std::vector<std::uint32_t> first, faces;  // faces around reference vertex v: faces[first[v] .. first[v + 1])
  std::vector<double> min_altitude;         // per reference face
  bool walk_only = true;
  struct Walk {
    ClosestPoint cp;
    bool converged = false;  // a local minimum within kMaxSteps
  };
  void build(const ReferenceSurface& r);
  // The walk alone from face `start` (< face count).
  Walk walk(const Vec3& p, std::uint32_t start, const Vec3* preferred) const;
  // The closest point: the walk from `hint` (~0u = none: Embree alone), then Embree seeded by the
  // walk's face (exact: the same answer as ReferenceSurface::closest_point), or the walk alone
  // when walk_only and its certificate holds.
  ClosestPoint closest_point(const Vec3& p, std::uint32_t hint, const Vec3* preferred) const;
  // The closest point on a face whose normal is within acos(min_dot) of `normal`: closest_point,
  // and when its face turns further away (the other wall of a thin plate or a crack, or the other
  // side of a sharp edge), Embree's nearest among the faces that do not.
  ClosestPoint closest_point_facing(const Vec3& p, std::uint32_t hint, const Vec3& normal, double min_dot) const;
};

// Per-round arrays of relax_and_project, kept across rounds.
struct RelaxBuffers {
  std::vector<int> fv;  // 3 vertex indices per face (-1 first: deleted)
  std::vector<Vec3> fnormal, fcentroid, pos;
  std::vector<double> farea;
  std::vector<std::uint8_t> revert;
};

struct State {
  Mesh& mesh;
  const RemeshParams& params;
  OpenMesh::EPropHandleT<bool> feature;
  OpenMesh::EPropHandleT<int> line;     // valid when the input had e:feature_line
  OpenMesh::VPropHandleT<std::uint8_t> vclass;
  OpenMesh::FPropHandleT<int> region;
  // Resampled blends (resample_blends' f:blend > 0) are kept as they are: their faces are never
  // split, flipped or collapsed and their vertices never move (valid only when the mesh has any).
  OpenMesh::FPropHandleT<int> blend;
  OpenMesh::VPropHandleT<std::uint8_t> locked_vertex;
  OpenMesh::VPropHandleT<double> size;  // target edge length per vertex
  OpenMesh::VPropHandleT<std::uint32_t> hint_face;
  OpenMesh::VPropHandleT<int> hint_segment;
  const ReferenceSurface* ref = nullptr;
  std::shared_ptr<const ReferenceSurface> own_ref;
  ReferenceWalk walk;  // over *ref
  RelaxBuffers relax;
  FeatureSegments segments;
  RemeshResult* result = nullptr;

  State(Mesh& m, const RemeshParams& p) : mesh(m), params(p) {}
  bool is_feature(EdgeHandle e) const { return mesh.property(feature, e); }
  VertexClass cls(VertexHandle v) const { return VertexClass(mesh.property(vclass, v)); }
  bool fixed(VertexHandle v) const { return cls(v) == VertexClass::Corner || cls(v) == VertexClass::LineEnd; }
  bool locked(VertexHandle v) const { return locked_vertex.is_valid() && mesh.property(locked_vertex, v); }
  bool locked(FaceHandle f) const { return blend.is_valid() && f.is_valid() && mesh.property(blend, f) > 0; }
  bool locked(EdgeHandle e) const {
    return blend.is_valid() && (locked(mesh.face_handle(mesh.halfedge_handle(e, 0))) || locked(mesh.face_handle(mesh.halfedge_handle(e, 1))));
  }
  double edge_target(HalfedgeHandle h) const {
    return 0.5 * (mesh.property(size, mesh.from_vertex_handle(h)) + mesh.property(size, mesh.to_vertex_handle(h)));
  }
};

// The quad around an interior edge: h = halfedge 0, o its opposite, a = to(h), b = to(o), c and d
// the vertices opposite the edge in h's and o's faces. A flip replaces edge ab by cd.
struct EdgeQuad {
  HalfedgeHandle h, o;
  VertexHandle a, b, c, d;
};
inline EdgeQuad edge_quad(const Mesh& m, EdgeHandle e) {
  const HalfedgeHandle h = m.halfedge_handle(e, 0), o = m.opposite_halfedge_handle(h);
  return {h, o, m.to_vertex_handle(h), m.to_vertex_handle(o), m.to_vertex_handle(m.next_halfedge_handle(h)),
          m.to_vertex_handle(m.next_halfedge_handle(o))};
}

// Whether every angle of triangle (a, b, c) is at least `min_angle` (in (0°, 90°)), decided
// without trigonometry when clearly so: the angle at a corner with edge vectors u, v is at least
// min_angle when u·v <= |u×v|·cot(min_angle) (cross_norm = |(b − a)×(c − a)|). Otherwise (near
// or below) the exact atan2 minimum decides.
inline bool all_angles_at_least(const Vec3& a, const Vec3& b, const Vec3& c, double cross_norm, double cot_min,
                                double min_angle) {
  const double bound = cross_norm * cot_min * (1 - 1e-9);
  if (OpenMesh::dot(b - a, c - a) <= bound && OpenMesh::dot(a - b, c - b) <= bound && OpenMesh::dot(a - c, b - c) <= bound)
    return true;
  return geom::triangle_angles(a, b, c).min() >= min_angle;
}

// Vertex classes from e:feature: 0 feature edges smooth, 2 a line vertex unless the line turns by
// more than corner_angle_deg there, otherwise (1 or >= 3) a corner / line end.
void classify_vertices(State& s, double corner_angle_deg);
// Whether the faces around from(h) that survive collapsing h (from into to, to keeping its
// position) stay valid: none degenerate or turned by 60° or more, none under 1° unless the fan
// already had a smaller angle.
bool surviving_fan_ok(const Mesh& m, HalfedgeHandle h);
// Whether flipping interior edge e is allowed and raises the smaller minimum angle of its two
// faces, which is under `below` (rad), by more than min_gain: valences of its ends stay >= 3,
// OpenMesh allows the flip, neither new face turns against the pair's mean normal, and the bend
// between the two faces grows by at most 5°.
bool flip_raises_min_angle(const Mesh& m, EdgeHandle e, double below, double min_gain);
// Collapses h (from into to) and merges the feature flags (and line ids) of the vanishing
// triangles' other two edges: the merged edge is a feature if either was. opp: the two
// triangles' far vertices (invalid on a boundary side).
void collapse_keeping_features(State& s, HalfedgeHandle h, VertexHandle opp[2]);
// The class of one vertex by the rule of classify_vertices.
VertexClass classify_vertex(const State& s, VertexHandle v, double cos_corner);
// Narrow strips between near-parallel dihedral feature lines (remesh_gaps.cpp): where the gap is
// under ratio × the local size the weaker line is released (its endpoints reclassified); where it
// is under the size, the sizes there are capped at 1.5 × the gap (not under floor_size).
struct StripResult {
  std::size_t released_edges = 0, capped_vertices = 0;
};
StripResult resolve_narrow_strips(State& s, double ratio, double corner_angle_deg, double floor_size);
// Merges fixed vertices (corners, line ends) closer than ratio × the size (remesh_gaps.cpp);
// returns the merges done. Leaves deleted elements for the caller's garbage collection.
std::size_t merge_close_fixed_vertices(State& s, double ratio, double corner_angle_deg);
// Final polish (remesh_polish.cpp): flips and smooth-vertex moves on the faces under target_deg
// that touch no corner or line end, up to `rounds` rounds; returns the operations done.
std::size_t polish_angles(State& s, double target_deg, int rounds);
// Segments from the current mesh's feature edges; sets hint_segment of line vertices.
void build_segments(State& s);

// One pass each; return the number of operations done.
// At most max_passes passes over the long edges (each pass splits the halves and new edges of
// the one before).
std::size_t split_long_edges(State& s, int max_passes = 32);
// The vertices the first split would add (Σ over edges of length / L − 1) per vertex of the
// target mesh (area / equilateral face of edge L, halved): ≫ 1 for a needle tessellation whose
// long edges lie side by side closer than L.
double split_excess(const State& s);
// Collapses edges shorter than short_ratio·L. long_ok: a new edge may be longer than 4/3 L when
// the edge it replaces already was (the clean-up of needle tessellations before the first split).
std::size_t collapse_short_edges(State& s, double short_ratio = 0.8, bool long_ok = false);
std::size_t flip_to_valence(State& s);
std::size_t flip_slivers(State& s);
// Tangential relaxation + projection (Jacobi, parallel); returns moves undone by the flip check.
std::size_t relax_and_project(State& s);

// Untangling (remesh/untangle.cpp): sizes of the faces' vertices and of their neighbours times
// `factor` (not under floor_size); returns the vertices whose size fell.
std::size_t shrink_sizes_at(State& s, const std::vector<FaceHandle>& faces, double factor, double floor_size);

// Chamfer recovery on the mesh (before remeshing); fills the recovery counts of the result,
// the vertices snapped to rank-3 (corner) points, and returns the number of vertices moved.
std::size_t recover_features(Mesh& mesh, const RemeshParams& params, RemeshResult& r,
                             std::vector<VertexHandle>& corners);

}  // namespace meshprep::remesh_detail
