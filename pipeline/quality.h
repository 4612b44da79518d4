// The normal-noise quality report (DESIGN.md "Normal-noise metrics", after Kobbelt & Botsch,
// Feature Sensitive Mesh Processing): normal jumps across edges, normal deviation and two-sided
// distance against the reference surface, triangle quality, valence regularity and topology.
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace meshprep {

class ReferenceSurface;

struct QualityParams {
  double feature_angle_deg = 30;   // edges whose normal jump exceeds this are feature edges (deg, default 30, [0,180]); an "e:feature" property decides instead when present
  double flat_angle_deg = 1;       // reference faces where the normal turns less than this over 1% of the bbox diagonal are "flat", else "blend" (deg, default 1, [0, feature_angle_deg])
  int samples_per_face = 7;        // sample points per face for deviation / distance (default 7, [1,64]; above 7 rounded up to a square k², sub-triangle centroids)
  bool self_intersections = true;  // BVH check of face pairs for self-intersection (default on)
  double histogram_bin_deg = 1;    // bin width of the angle histograms (deg, default 1, [0.01, 45])
  std::size_t max_examples = 16;   // self-intersecting face pairs listed as examples (default 16, [0, 10000])
};

// Names, units, ranges and docs of QualityParams' fields (quality/params.cpp).
const ParamTable<QualityParams>& quality_param_table();

// Fixed-width histogram over [lo_deg, lo_deg + bin_width_deg · counts.size()).
struct Histogram {
  double lo_deg = 0;
  double bin_width_deg = 1;
  std::vector<std::uint64_t> counts;
  std::vector<double> area_fractions;  // only for area-weighted histograms (normal deviation)
};

// Unweighted statistics of a set of angles (one value per edge).
struct AngleStats {
  std::size_t count = 0;
  double mean_deg = 0, std_deg = 0, min_deg = 0, max_deg = 0;
  double p25_deg = 0, p50_deg = 0, p75_deg = 0, p95_deg = 0, p99_deg = 0;
  double iqr_deg = 0;  // p75 - p25: the spread (a clean cylinder shows two spikes, a noisy one a smear)
  Histogram histogram;
};

struct NormalJumpReport {
  double feature_angle_deg = 30;
  bool features_from_property = false;  // true when the mesh's "e:feature" property decided
  AngleStats non_feature, feature;      // interior edges only
};

// Area-weighted statistics of sample angles (normal deviation).
struct DeviationStats {
  std::size_t samples = 0;
  double area = 0;        // total weight (area) of these samples
  double mean_deg = 0, rms_deg = 0, max_deg = 0;
  double p50_deg = 0, p95_deg = 0, p99_deg = 0;  // area-weighted percentiles
  double area_fraction_over_1deg = 0, area_fraction_over_5deg = 0, area_fraction_over_10deg = 0;
  Histogram histogram;
};

// Region classes of the reference at the closest point.
enum class RegionClass : std::uint8_t { Flat = 0, Blend = 1, Feature = 2 };

// How the reference's triangles fit together (its edges grouped by end points): what decides
// whether its normals have a meaningful sign.
struct ReferenceOrientation {
  std::size_t boundary_edges = 0;      // edges of one face
  std::size_t nonmanifold_edges = 0;   // edges of more than two faces
  std::size_t inconsistent_edges = 0;  // edges whose two faces run the same way along them
  double volume = 0;                   // signed enclosed volume (meaningful when closed)
  // Closed, manifold, consistently oriented and outward: normals can be compared with their sign.
  bool oriented() const { return boundary_edges == 0 && nonmanifold_edges == 0 && inconsistent_edges == 0 && volume > 0; }
  // Its faces agree with each other (open or closed), so a result facing against it is wrong.
  bool consistent() const { return nonmanifold_edges == 0 && inconsistent_edges == 0; }
  std::string describe() const;
};

struct NormalDeviationReport {
  DeviationStats all;
  DeviationStats flat, blend, feature;  // split by the class of the reference face hit
  double flat_angle_deg = 1;
  // Against a reference that is not oriented() the angle is between lines, min(a, 180° - a), at
  // most 90°: a face of an inconsistently wound or open reference has no outside.
  bool orientation_free = false;
  std::string reference_orientation;  // ReferenceOrientation::describe()
  bool reference_consistent = true;   // ReferenceOrientation::consistent()
  // Area share of the output whose normal is more than 90° from the reference's (before any
  // folding): near 1 means the result faces the other way.
  double opposed_area_fraction = 0;
};

struct DistanceReport {
  double hausdorff = 0, rms = 0, mean = 0;     // two-sided, absolute (input units)
  double forward_max = 0, backward_max = 0;    // output→reference, reference→output
  double forward_rms = 0, backward_rms = 0, forward_mean = 0, backward_mean = 0;
  double reference_bbox_diagonal = 0;
  double hausdorff_rel = 0, rms_rel = 0, mean_rel = 0;  // divided by reference_bbox_diagonal
  std::size_t forward_samples = 0, backward_samples = 0;
};

struct TriangleQualityReport {
  double min_angle_deg = 0, max_angle_deg = 0, mean_min_angle_deg = 0;
  double max_aspect_ratio = 0, mean_aspect_ratio = 0;  // over non-degenerate faces
  std::size_t degenerate_faces = 0;                    // zero area (relative to the longest edge²)
  std::size_t count_min_angle_below_1deg = 0, count_min_angle_below_5deg = 0;
  std::size_t count_min_angle_below_10deg = 0, count_min_angle_below_20deg = 0;
  std::size_t count_max_angle_above_160deg = 0, count_max_angle_above_170deg = 0;
  std::size_t count_aspect_above_10 = 0, count_aspect_above_100 = 0;  // degenerate faces included
  // OpenFOAM's triangle quality (surfaceCheck): area / (3·sqrt(3)/4 · circumradius²), 1 for an
  // equilateral triangle, 0 collapsed; CFD meshing wants it at 0.1 or more.
  double min_quality = 0;
  std::size_t count_quality_below_0_1 = 0;
  Histogram min_angle_histogram;  // 0..60 deg, 5 deg bins
  Histogram max_angle_histogram;  // 60..180 deg, 5 deg bins
};

struct ValenceReport {
  std::vector<std::size_t> interior_histogram;  // index = valence
  std::vector<std::size_t> boundary_histogram;  // index = valence (4 is regular on a boundary)
  std::size_t interior_vertices = 0, boundary_vertices = 0, isolated_vertices = 0;
  double valence6_share = 0;  // interior vertices of valence 6 / interior vertices
};

struct TopologyReport {
  std::size_t vertices = 0, edges = 0, faces = 0;  // non-deleted
  std::size_t components = 0;                      // face-connected components, cut at non-manifold edges (surfaceCheck's zones)
  std::size_t connected_parts = 0;                 // faces connected through any edge (surfaceCheck's unconnected parts)
  std::size_t boundary_edges = 0, boundary_loops = 0;  // edges with one face (by end positions); loops of the halfedge mesh (cut non-manifold edges included)
  std::size_t nonmanifold_edges = 0;     // geometric: edges (by endpoint positions) shared by > 2 faces
  std::size_t nonmanifold_vertices = 0;  // vertices whose one-ring has more than one fan
  std::size_t isolated_vertices = 0;
  bool orientation_consistent = true;    // a halfedge mesh is consistently oriented by construction
  bool self_intersections_checked = false;
  std::size_t self_intersecting_pairs = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> self_intersection_examples;  // face indices
  long long euler_characteristic = 0;    // V - E + F over non-isolated elements
  std::size_t closed_components = 0;
  long long genus = 0;                   // sum of genera of the closed components
  bool closed = false;                   // every edge has two faces (no boundary or non-manifold edge; at least one face), as surfaceCheck's "closed"
  bool manifold = true;                  // no non-manifold edges or vertices
  std::optional<double> volume;          // signed enclosed volume, closed meshes only
};

// One region (CFD patch) of the output: what an engineer compares patch by patch.
struct RegionQuality {
  int id = 0;
  std::size_t faces = 0;
  double min_angle_deg = 0;                         // over the region's faces (0 without faces)
  std::optional<double> normal_deviation_p95_deg;   // area-weighted, as the whole report's; with a reference
  std::optional<double> normal_deviation_max_deg;
  std::optional<double> area_fraction_over_5deg;
};

struct QualityReport {
  std::vector<RegionQuality> regions;  // by region id (0 .. the largest a face has)
  TopologyReport topology;
  NormalJumpReport normal_jump;
  std::optional<NormalDeviationReport> normal_deviation;  // only with a reference
  std::optional<DistanceReport> distance;                 // only with a reference
  TriangleQualityReport triangle_quality;
  ValenceReport valence;
  double time_s = 0;
};

// Per-face values of the report for a viewer (service/vtk_output.h writes them into a .vtp), one
// per non-deleted face in the mesh's face order.
struct QualityFaceFields {
  std::vector<float> normal_deviation_deg;      // largest over the face's samples; empty without a reference
  std::vector<float> min_angle_deg;             // smallest interior angle
  std::vector<float> triangle_quality;          // OpenFOAM's (1 equilateral, 0 collapsed)
  std::vector<std::uint8_t> self_intersecting;  // 1: the face is in a crossing pair; empty when not checked
  // Faces are flagged from the first kMaxFlaggedPairs pairs; more crossed (a fan-like soup): the
  // flags are a subset.
  static constexpr std::size_t kMaxFlaggedPairs = std::size_t{1} << 20;
  bool self_intersections_complete = true;
};

// Computes the report. `reference` may be null (no deviation / distance). Throws
// Error(InvalidJob) on out-of-range params, Cancelled when ctx is cancelled. `fields` (when
// given) also receives the per-face values; the report is the same either way.
QualityReport compute_quality(const Mesh& mesh, const QualityParams& params, const ReferenceSurface* reference,
                              Context& ctx, QualityFaceFields* fields = nullptr);

}  // namespace meshprep
