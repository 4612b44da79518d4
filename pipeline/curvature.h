// Principal curvatures and directions per vertex by a least-squares fit of a height function
// h = a x² + b xy + c y² over a k-ring neighbourhood in the tangent frame (the osculating
// paraboloid; Hamann 1993, Taubin 1995's tensor view of the same second fundamental form).
// Neighbourhoods never reach across feature edges: the walk does not expand from feature
// vertices, and a feature vertex is fitted once per smooth sector between its feature edges.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/results.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshprep {

// Fixed-width histogram over [lo, lo + bin_width · counts.size()); values outside go to the end bins.
struct ValueHistogram {
  double lo = 0;
  double bin_width = 0;
  std::vector<std::uint64_t> counts;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("lo", lo, "", "lower end of the first bin");
    v("bin_width", bin_width, "", "width of every bin");
    v("counts", counts, "", "values per bin; values outside go to the end bins");
  }
};

struct CurvatureStats {
  std::size_t vertices = 0;
  std::size_t undefined_vertices = 0;
  double kmax_min = 0, kmax_max = 0;
  double kmin_min = 0, kmin_max = 0;
  double abs_kmax_p50 = 0, abs_kmax_p95 = 0, abs_kmax_p99 = 0;
  double ratio_p50 = 0;
  ValueHistogram kmax;
  ValueHistogram ratio;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("vertices", vertices, "", "vertices with an estimate");
    v("undefined_vertices", undefined_vertices, "", "isolated or fully degenerate neighbourhoods: κ = 0, directions zero");
    v("kmax_min", kmax_min, "1/length", "smallest signed κmax");
    v("kmax_max", kmax_max, "1/length", "largest signed κmax");
    v("kmin_min", kmin_min, "1/length", "smallest signed κmin");
    v("kmin_max", kmin_max, "1/length", "largest signed κmin");
    v("abs_kmax_p50", abs_kmax_p50, "1/length", "median of |κmax|");
    v("abs_kmax_p95", abs_kmax_p95, "1/length", "95th percentile of |κmax|");
    v("abs_kmax_p99", abs_kmax_p99, "1/length", "99th percentile of |κmax|");
    v("ratio_p50", ratio_p50, "", "median of κmin/κmax (1 sphere, 0 cylinder, -1 saddle)");
    v("kmax_histogram", kmax, "1/length", "histogram of signed κmax over [-K, K], K = abs_kmax_p99");
    v("ratio_histogram", ratio, "", "histogram of κmin/κmax over [-1, 1], vertices with κmax == 0 left out");
  }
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
