// Internals of the remesh stage shared by its files: the working state (property handles, the
// reference and the input's feature polylines for projection) and the phases.
#pragma once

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

struct State {
  Mesh& mesh;
  const RemeshParams& params;
  OpenMesh::EPropHandleT<bool> feature;
  OpenMesh::EPropHandleT<int> line;     // valid when the input had e:feature_line
  OpenMesh::VPropHandleT<std::uint8_t> vclass;
  OpenMesh::FPropHandleT<int> region;
  OpenMesh::VPropHandleT<double> size;  // target edge length per vertex
  OpenMesh::VPropHandleT<std::uint32_t> hint_face;
  OpenMesh::VPropHandleT<int> hint_segment;
  const ReferenceSurface* ref = nullptr;
  std::shared_ptr<const ReferenceSurface> own_ref;
  FeatureSegments segments;
  RemeshResult* result = nullptr;

  State(Mesh& m, const RemeshParams& p) : mesh(m), params(p) {}
  bool is_feature(EdgeHandle e) const { return mesh.property(feature, e); }
  VertexClass cls(VertexHandle v) const { return VertexClass(mesh.property(vclass, v)); }
  bool fixed(VertexHandle v) const { return cls(v) == VertexClass::Corner || cls(v) == VertexClass::LineEnd; }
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

// Vertex classes from e:feature: 0 feature edges smooth, 2 a line vertex unless the line turns by
// more than corner_angle_deg there, otherwise (1 or >= 3) a corner / line end.
void classify_vertices(State& s, double corner_angle_deg);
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
std::size_t split_long_edges(State& s);
std::size_t collapse_short_edges(State& s);
std::size_t flip_to_valence(State& s);
std::size_t flip_slivers(State& s);
// Tangential relaxation + projection (Jacobi, parallel); returns moves undone by the flip check.
std::size_t relax_and_project(State& s);

// Chamfer recovery on the mesh (before remeshing); fills the recovery counts of the result,
// the vertices snapped to rank-3 (corner) points, and returns the number of vertices moved.
std::size_t recover_features(Mesh& mesh, const RemeshParams& params, RemeshResult& r,
                             std::vector<VertexHandle>& corners);

}  // namespace meshprep::remesh_detail
