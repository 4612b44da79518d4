// Internal to the quality report: the flat copy of the mesh every metric works on, and the
// statistics helpers. Not part of the public API (include pipeline/quality.h instead).
#pragma once

#include "pipeline/quality.h"

#include <array>
#include <cstdint>
#include <vector>

namespace meshprep {
class ReferenceSurface;
}

namespace meshprep::quality_detail {

// Compact flat arrays of the non-deleted part of the mesh.
struct FlatMesh {
  std::vector<double> positions;          // x y z per compact vertex
  std::vector<std::uint32_t> triangles;   // 3 compact vertex indices per compact face
  std::vector<Vec3> normals;              // unit face normals (zero for zero-area faces)
  std::vector<double> areas;              // face areas
  std::vector<std::uint32_t> vertex_of_handle;  // handle idx -> compact vertex (~0u if deleted)
  std::vector<std::uint32_t> face_of_handle;    // handle idx -> compact face (~0u if deleted)
  std::size_t face_count() const { return triangles.size() / 3; }
  std::size_t vertex_count() const { return positions.size() / 3; }
  Vec3 vertex(std::uint32_t v) const { return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]}; }
  Vec3 corner(std::size_t f, int k) const { return vertex(triangles[3 * f + k]); }
};

FlatMesh flatten(const Mesh& mesh);

// Histogram with bins of `bin_width` from lo to hi (the last bin takes values up to hi and above).
Histogram make_histogram(double lo, double hi, double bin_width);
std::size_t histogram_bin(const Histogram& h, double value);

// Unweighted stats (exact order statistics by selection, nearest-rank percentiles). Reorders `values`.
AngleStats angle_stats(std::vector<double>& values, double bin_width_deg);

// A sample with its area weight.
struct WeightedAngle {
  float angle_deg;
  float weight;
};
// Smallest value whose cumulative weight reaches q · total weight. Reorders `values`. O(n) expected.
double weighted_percentile(std::vector<WeightedAngle>& values, double q);

// Barycentric sample points for a face: strictly interior, so a sample never sits on an edge.
std::vector<std::array<double, 3>> sample_barycentrics(int samples_per_face);

// For every vertex the lowest-index face using it (~0u for isolated vertices): each vertex is
// queried once, from its owner face, which also supplies the search hint.
std::vector<std::uint32_t> vertex_owner_faces(const std::vector<std::uint32_t>& triangles, std::size_t vertex_count);

// Region class of every reference face: feature neighbourhood (a vertex on a feature, boundary or
// non-manifold edge), else flat or blend by its scaled bend (see quality_reference.cpp).
// With `orientation`, also how the reference's faces fit together along its edges.
std::vector<RegionClass> reference_face_classes(const ReferenceSurface& reference, double feature_angle_deg,
                                                double flat_angle_deg, ReferenceOrientation* orientation = nullptr);

// Per-sample results of the forward pass (output faces → reference).
struct ForwardSamples {
  std::vector<WeightedAngle> deviation;   // one per face sample
  std::vector<std::uint8_t> region;       // RegionClass per sample
  double sum_wd = 0, sum_wd2 = 0, weight = 0, max_distance = 0;  // distance accumulators (vertices in max only)
  double max_deviation_deg = 0;
  double opposed_weight = 0;  // weight of samples more than 90° from the reference normal (unfolded)
  std::size_t samples = 0;
};
// orientation_free: angles between lines, min(a, 180° - a).
ForwardSamples sample_forward(const FlatMesh& mesh, const ReferenceSurface& reference,
                              const std::vector<RegionClass>& classes, const QualityParams& params,
                              bool orientation_free);

NormalJumpReport normal_jump(const Mesh& mesh, const FlatMesh& flat, const QualityParams& params);
NormalDeviationReport normal_deviation(ForwardSamples& forward, const QualityParams& params);
DistanceReport distance(const FlatMesh& mesh, const ReferenceSurface& reference, const ForwardSamples& forward,
                        const QualityParams& params);
TriangleQualityReport triangle_quality(const FlatMesh& mesh);
ValenceReport valence(const Mesh& mesh);
TopologyReport topology(const Mesh& mesh, const FlatMesh& flat, const QualityParams& params, Context& ctx);

}  // namespace meshprep::quality_detail
