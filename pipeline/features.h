// The `features` stage: sharp feature edges by a dihedral-angle band plus boundary and region
// borders, vertex classes (smooth / line / corner / line end), feature lines chained between
// corners with stable ids and short-line trimming, an optional robust mode that denoises the
// normal field first (bilateral normal filtering, Zheng et al. 2011), and principal curvatures
// and directions per vertex over neighbourhoods that stop at features (see curvature.h).
// Results travel to later stages as mesh properties (pipeline/core/mesh.h names).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"
#include "pipeline/core/results.h"
#include "pipeline/curvature.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshprep {

// Ranges, units and docs: features_param_table() (the one declaration; defaults are the initialisers).
struct FeaturesParams {
  // An interior edge is a feature when the angle between its two face normals exceeds this (deg, 0
  // = flat; OpenFOAM's includedAngle is 180 minus this; 180 = boundaries and region borders only).
  double angle_deg = 30;
  // ... and is at most this (the upper end of the angle band; CGAL #3997).
  double max_angle_deg = 180;
  // A vertex with two feature edges is a corner when the line turns by more than this there (deg, 0
  // = straight).
  double corner_angle_deg = 60;
  // Drop dihedral feature lines shorter than this (input units); 0 = min_line_length_rel decides.
  double min_line_length = 0;
  // Drop dihedral feature lines shorter than this fraction of the bbox diagonal, used when
  // min_line_length is 0 (resolve_length).
  double min_line_length_rel = 0;
  // Drop dihedral feature lines with fewer edges than this. Lines containing a boundary or
  // region-border edge are never dropped.
  std::size_t min_line_edges = 0;
  // Filter the face normals first (bilateral normal filtering) so scanner noise does not create
  // spurious features; the positions are not changed.
  bool robust = false;
  // Bilateral filter iterations in robust mode.
  int robust_iterations = 10;
  // Range (normal-difference) sigma of the bilateral filter, in units of |n_i - n_j| (unit normals:
  // 2 sin(angle/2)).
  double robust_sigma_normal = 0.4;
  // Spatial sigma of the bilateral filter as a multiple of the mean distance between the centroids
  // of edge-adjacent faces (scale free).
  double robust_sigma_spatial_rel = 0.5;
  // Compute principal curvatures and directions per vertex (v:kmin, v:kmax, v:dmin, v:dmax).
  bool curvature = true;
  // Neighbourhood of the curvature fit in edge rings, never crossing a feature.
  int curvature_rings = 2;
  // Bins of the curvature histograms in the result.
  int curvature_histogram_bins = 20;
};

// Names, units, ranges and docs of FeaturesParams' fields (features/params.cpp).
const ParamTable<FeaturesParams>& features_param_table();

struct FeaturesResult {
  std::size_t edges = 0;
  std::size_t feature_edges = 0;
  std::size_t boundary_edges = 0;
  std::size_t region_border_edges = 0;
  std::size_t dihedral_edges = 0;
  std::size_t lines = 0;
  std::size_t closed_lines = 0;
  std::size_t corners = 0;
  std::size_t line_vertices = 0;
  std::size_t line_ends = 0;
  double total_length = 0;
  std::size_t lines_dropped = 0;
  std::size_t edges_dropped = 0;
  double min_line_length_used = 0;
  bool robust = false;
  double robust_mean_normal_change_deg = 0;
  bool curvature_computed = false;
  CurvatureStats curvature;
  double filter_time_s = 0, dihedral_time_s = 0, lines_time_s = 0, curvature_time_s = 0;
  double time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("edges", edges, "", "edges of the mesh (not deleted)");
    v("feature_edges", feature_edges, "", "edges flagged e:feature after trimming");
    v("boundary_edges", boundary_edges, "", "of those: boundary edges (always features)");
    v("region_border_edges", region_border_edges, "", "of those: interior edges between two regions (always features)");
    v("dihedral_edges", dihedral_edges, "", "of those: interior same-region edges in the angle band");
    v("lines", lines, "", "feature lines after trimming");
    v("closed_lines", closed_lines, "", "of those: closed loops (no corner or end on them)");
    v("corners", corners, "", "vertices of class Corner");
    v("line_vertices", line_vertices, "", "vertices of class Line");
    v("line_ends", line_ends, "", "vertices of class LineEnd");
    v("total_length", total_length, "input units", "summed length of the feature edges");
    v("lines_dropped", lines_dropped, "", "lines removed by min_line_length(_rel) / min_line_edges");
    v("edges_dropped", edges_dropped, "", "feature edges un-marked with them");
    v("min_line_length_used", min_line_length_used, "input units", "absolute length bound applied");
    v("robust", robust, "", "the normal field was filtered");
    v("robust_mean_normal_change_deg", robust_mean_normal_change_deg, "deg", "mean angle between raw and filtered face normals");
    v("curvature_computed", curvature_computed, "", "principal curvatures were computed");
    v("curvature", null_unless(curvature_computed, curvature), "", "summary of v:kmin / v:kmax (null unless curvature_computed)");
    v("filter_time_s", filter_time_s, "s", "robust-mode normal filtering");
    v("dihedral_time_s", dihedral_time_s, "s", "edge classification");
    v("lines_time_s", lines_time_s, "s", "line chaining and trimming");
    v("curvature_time_s", curvature_time_s, "s", "curvature fit");
    v("time_s", time_s, "s", "whole stage");
  }
};

// Detects features and writes e:feature, e:feature_line, v:class (and the curvature properties
// when params.curvature) on `mesh`, replacing earlier values. Geometry and connectivity are not
// changed. Throws Error(InvalidJob) for out-of-range params, Cancelled when ctx is cancelled.
FeaturesResult detect_features(Mesh& mesh, const FeaturesParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
FeaturesResult detect_features(Mesh& mesh, const FeaturesParams& params = {});

// A feature line as a polyline: the vertex positions in walking order. A closed line does not
// repeat its first point; the segment back from the last point to the first is implied.
struct FeatureLine {
  int id = 0;
  std::vector<Vec3> points;
  bool closed = false;
};

// The feature lines of a mesh, chained from e:feature and v:class exactly as detect_features
// numbers them (so `id` equals e:feature_line of the line's edges on a mesh it just processed).
// Empty when the mesh has no e:feature property.
std::vector<FeatureLine> feature_lines(const Mesh& mesh);

// Handles of the feature and curvature properties. `find_` leaves a handle invalid when the
// property is absent; `feature_properties` adds the missing feature ones (edges false / -1,
// vertices Smooth; the curvature handles are only looked up: store_curvature adds them).
struct FeatureHandles {
  OpenMesh::EPropHandleT<bool> edge_feature;
  OpenMesh::EPropHandleT<int> edge_line;
  OpenMesh::VPropHandleT<std::uint8_t> vertex_class;
  OpenMesh::VPropHandleT<double> kmin, kmax;
  OpenMesh::VPropHandleT<Vec3> dmin, dmax;
};
FeatureHandles find_feature_properties(const Mesh& mesh);
FeatureHandles feature_properties(Mesh& mesh);

// Convenience reads (one property lookup per call: use the handles in loops).
bool is_feature_edge(const Mesh& mesh, EdgeHandle e);             // false without e:feature
VertexClass vertex_class(const Mesh& mesh, VertexHandle v);       // Smooth without v:class

}  // namespace meshprep
