// Evaluation of a CSG solid (pipeline/csg_tree.h): its bounding box, exact point membership, and
// the exact deviation of a mesh from the CSG surface (the report's `exact_deviation`). The
// exact tri-dexels the `isosurface` stage extracts from are private (extract/csg_dexel.h).
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/csg_tree.h"

#include <cstddef>
#include <utility>

namespace meshprep {

// Axis-aligned box containing the solid (tight for primitives without transform; a rotated
// primitive's box is the box of its rotated local box; difference: the first child's box;
// intersection: the intersection of the children's boxes). Throws Error(InvalidInput) for a
// mesh primitive without a loaded soup, Error(InvalidJob) for a structurally invalid tree.
std::pair<Vec3, Vec3> csg_bounds(const CsgTree& tree);

// Exact point membership (closed set: points on the surface count as inside, up to rounding).
// Compiles the tree on every call.
bool csg_contains(const CsgTree& tree, const Vec3& p);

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
