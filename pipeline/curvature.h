// Principal curvatures and directions per vertex by a least-squares fit of a height function
// h = a x² + b xy + c y² over a k-ring neighbourhood in the tangent frame (the osculating
// paraboloid; Hamann 1993, Taubin 1995's tensor view of the same second fundamental form).
// Neighbourhoods never reach across feature edges: the walk does not expand from feature
// vertices, and a feature vertex is fitted once per smooth sector between its feature edges.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshprep {

// Fixed-width histogram over [lo, lo + bin_width · counts.size()); values outside go to the end bins.
struct ValueHistogram {
  double lo = 0;
  double bin_width = 0;
  std::vector<std::uint64_t> counts;
};

struct CurvatureStats {
  std::size_t vertices = 0;            // vertices with an estimate
  std::size_t undefined_vertices = 0;  // isolated or fully degenerate neighbourhoods: κ = 0, directions zero
  double kmax_min = 0, kmax_max = 0;   // signed κmax range (1/length)
  double kmin_min = 0, kmin_max = 0;   // signed κmin range (1/length)
  double abs_kmax_p50 = 0, abs_kmax_p95 = 0, abs_kmax_p99 = 0;  // percentiles of |κmax| (1/length)
  double ratio_p50 = 0;                // median of κmin/κmax (1 sphere, 0 cylinder, -1 saddle)
  ValueHistogram kmax;                 // signed κmax over [-K, K], K = abs_kmax_p99 (1/length)
  ValueHistogram ratio;                // κmin/κmax over [-1, 1], vertices with κmax == 0 left out
};

// Per vertex (index = vertex idx): signed principal curvatures, |kmax| >= |kmin|, positive =
// convex, and unit principal directions (zero when undefined).
struct CurvatureField {
  std::vector<double> kmin, kmax;
  std::vector<Vec3> dmin, dmax;
  std::vector<std::uint8_t> defined;
};

// Unit face normals (zero for zero-area or deleted faces) and face areas, by face index.
void compute_face_geometry(const Mesh& mesh, std::vector<Vec3>& normals, std::vector<double>& areas);

// The fit at every vertex. `face_normals`/`face_areas` by face index (compute_face_geometry or a
// filtered normal field), `edge_feature` by edge index (non-zero = feature), rings in [1, 4].
CurvatureField compute_curvature(const Mesh& mesh, const std::vector<Vec3>& face_normals,
                                 const std::vector<double>& face_areas,
                                 const std::vector<std::uint8_t>& edge_feature, int rings);

// Summary with `bins` bins per histogram (bins >= 1).
CurvatureStats curvature_stats(const CurvatureField& field, int bins);

// Writes the field into v:kmin, v:kmax, v:dmin, v:dmax (added when missing).
void store_curvature(Mesh& mesh, const CurvatureField& field);

}  // namespace meshprep
