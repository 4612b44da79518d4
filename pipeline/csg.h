// Evaluation of a CSG solid (pipeline/csg_tree.h): its bounding box, exact point membership,
// exact tri-dexels on a grid (the input of Extended Marching Cubes, Kobbelt et al. 2001 §3),
// and the exact deviation of a mesh from the CSG surface (for the report).
//
// Exactness. Along a line every primitive's inside set is computed in closed form (sphere,
// capsule, capped cylinder: quadratics solved around the point of the line nearest the centre /
// axis; box: slabs; torus: the quartic's real roots bracketed between the roots of its
// derivatives, bisected to the last bit and polished by Newton on the tube's distance function;
// mesh: crossings with the triangles by a watertight 2D edge test, parity), with the exact
// outward normal at every end. Booleans are interval set operations along the line (normals of
// subtracted parts flipped). A transform maps the line into the child's frame (an affine map
// keeps lines straight and the line parameter unchanged); normals map by the inverse transpose.
// Milling: a flat tool swept along a segment is the convex set {q : q - p0 - τv ∈ C, τ ∈ [0,1]}
// for the tool cylinder C; along a line (parameter λ) its inside set is the λ-projection of a
// planar convex region in (λ, τ) bounded by one conic (the tool side) and four lines (tool ends,
// τ = 0, 1), found exactly as the extreme λ over the region's vertices and the conic's
// λ-extreme points. A ball tool (length >= 2·radius) is the capsule swept by its ball (a capsule
// again) united with its shank swept as a flat tool. At crease points (two constraints active)
// the normal is the adjacent face normal facing the line's travel most (entering: most opposed).
// Limits of "exact": a line grazing a surface (within ~1e-15 relative of tangency) has an
// ill-conditioned crossing (error up to ~sqrt(eps)·radius, inherent to the data); a milling
// segment within ~1e-8 rad of a grid axis but not parallel to it is solved as parallel (error
// ~ angle · segment length). Measured: random tool paths vs bisection of point membership agree
// to <= 7e-15 relative elsewhere.
// Lines lying in a face plane of a box follow TriDexel::inside's convention for points on a
// crossing (inside on a leaving face, outside on an entering one), so the three lines through a
// grid vertex on a grid-aligned face agree.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/csg_tree.h"
#include "pipeline/dexel.h"

#include <cstddef>
#include <memory>
#include <utility>

namespace meshprep {

namespace csg_detail {
struct Compiled;
}

// Axis-aligned box containing the solid (tight for primitives without transform; a rotated
// primitive's box is the box of its rotated local box; difference: the first child's box;
// intersection: the intersection of the children's boxes). Throws Error(InvalidInput) for a
// mesh primitive without a loaded soup, Error(InvalidJob) for a structurally invalid tree.
std::pair<Vec3, Vec3> csg_bounds(const CsgTree& tree);

// Exact tri-dexels of the solid on `grid`: crossings tagged with the index of the primitive
// (pre-order index of the leaf among the tree's primitives; milling segments count one each,
// a ball-tool segment two). Lines run in parallel; each primitive is tested only on the lines
// crossing its bounding box (a milling path is a balanced box tree over its segments).
TriDexel csg_dexels(const CsgTree& tree, const Grid& grid);

// Exact point membership (closed set: points on the surface count as inside, up to rounding).
// Compiles the tree on every call; use CsgSolid for many points.
bool csg_contains(const CsgTree& tree, const Vec3& p);

// A CSG tree compiled once (flat primitive array with child-frame maps, boxes, mesh bins) for
// many queries. Thread-safe queries. The tree's mesh soups are copied; the tree may go away.
class CsgSolid {
 public:
  explicit CsgSolid(const CsgTree& tree);
  ~CsgSolid();
  CsgSolid(CsgSolid&&) noexcept;
  CsgSolid& operator=(CsgSolid&&) noexcept;
  std::pair<Vec3, Vec3> bounds() const;
  bool contains(const Vec3& p) const;
  TriDexel dexels(const Grid& grid) const;

 private:
  std::unique_ptr<csg_detail::Compiled> c_;
};

struct CsgMeasureParams {
  // Sample points per face: 1 (centroid) or 4 (centroid + the 3 points (2/3,1/6,1/6)...) or 7
  // (those + the 3 edge midpoints pulled 1/6 towards the centroid). Default 4, one of {1, 4, 7}.
  int samples_per_face = 4;
  // A candidate closest point counts as on the CSG boundary when the composite's membership
  // differs on the two sides of it at this offset, fraction of the bbox diagonal. Default 1e-9,
  // range (0, 1e-3].
  double boundary_probe_rel = 1e-9;
};

struct CsgDeviation {
  std::size_t faces = 0;            // non-deleted faces measured
  std::size_t samples = 0;          // sample points (faces · samples_per_face)
  double area = 0;                  // mesh area
  // Area share of the mesh whose face normal is more than 1° / 5° / 10° off the exact surface
  // normal at the sample's closest surface point (each sample weighs area / samples_per_face).
  double share_over_1deg = 0, share_over_5deg = 0, share_over_10deg = 0;
  double normal_p50_deg = 0, normal_p95_deg = 0, normal_max_deg = 0;  // area-weighted percentiles
  // Distance from the mesh (samples and vertices for the max; area-weighted samples for the
  // RMS) to the exact surface, in input units and relative to the CSG bbox diagonal.
  double max_distance = 0, rms_distance = 0;
  double max_distance_rel = 0, rms_distance_rel = 0;
  double bbox_diagonal = 0;          // of csg_bounds
  std::size_t crease_samples = 0;    // samples whose closest point lies on a crease of two primitives
  // false when a primitive sits under a non-uniform scale: its closest point is then the image
  // of the child-frame closest point (an upper bound on the distance), not the exact one.
  bool exact = true;
};

// Deviation of `mesh` from the surface of `tree`. Closest boundary point of a sample: for every
// primitive near it the exact closest point on that primitive's surface, kept when it lies on
// the composite's boundary; near creases the closest point of the intersection curve of two
// primitive surfaces (projected by alternating projections and a tangent step). The normal is
// the exact surface normal there; on an edge of a primitive (box, cylinder rim) or on a crease
// of two primitives it is the adjacent face normal closest to the mesh face normal. Exact for
// samples nearer the surface than its feature size (tool radius, primitive size); for samples far
// inside overlapping primitives the crease search is local (an upper bound on the distance).
// Cost ~20 µs per sample near a 50-segment milling path (2 threads).
CsgDeviation measure_against_csg(const Mesh& mesh, const CsgTree& tree, const CsgMeasureParams& params = {});

}  // namespace meshprep
