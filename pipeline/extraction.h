// What the two grid-extraction stages share: `isosurface` (isosurface.h: CSG and volume inputs)
// and `wrap` (wrap.h: meshes) both size a padded cubic grid around the solid and run Extended
// Marching Cubes (Kobbelt et al. 2001) on its tri-dexel Hermite data with these parameters, and
// both report the grid and what the extractor achieved.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"

#include <array>
#include <cstddef>
#include <string>
#include <type_traits>

namespace meshprep {

// A regular grid of n[0] x n[1] x n[2] vertices (n-1 cells per axis) with spacing h.
struct Grid {
  Vec3 origin{0, 0, 0};        // position of vertex (0, 0, 0)
  double h = 1;                // cell size (cubic cells)
  std::array<int, 3> n{0, 0, 0};  // vertices per axis

  Vec3 vertex(int i, int j, int k) const { return origin + h * Vec3(i, j, k); }
  std::size_t cell_count() const {
    return n[0] < 2 || n[1] < 2 || n[2] < 2 ? 0
                                            : std::size_t(n[0] - 1) * std::size_t(n[1] - 1) * std::size_t(n[2] - 1);
  }
};

struct ExtractionParams {
  // Cells along the longest side of the padded bounding box. Default 128 (wrap) / 0 = automatic
  // (isosurface), range [4, max_resolution].
  int resolution = 128;
  // Cell size in input units; when > 0 it replaces `resolution`. Default 0, range >= 0.
  double voxel_size = 0;
  // Empty cells around the bounding box on every side. Default 2, range [1, 16].
  int padding_cells = 2;
  // Cap on cells per axis (the job's; beyond it Error(ResourceLimit)). Default 2048, range [4, 8192].
  int max_resolution = 2048;
  // Extended Marching Cubes: a cell whose normals span a cone wider than feature_angle_deg gets
  // a feature point (180 = plain Marching Cubes), a corner beyond corner_angle_deg; relative
  // singular values below singular_value_threshold are dropped; flips connect neighbouring
  // feature points; max_faces caps the output.
  double feature_angle_deg = 30;
  double corner_angle_deg = 30;
  double singular_value_threshold = 0.1;
  bool flip_features = true;
  std::size_t max_faces = 50'000'000;
};

// What Extended Marching Cubes achieved (the `surface` of both stages' results).
struct IsosurfaceResult {
  std::size_t band_cells = 0;        // cells visited (touched by a crossing, plus band closure)
  std::size_t closure_cells = 0;     // of those, added because a neighbour's face had a sign change
  std::size_t surface_cells = 0;     // cells with a sign change (a patch)
  std::size_t loops = 0;             // patch components
  std::size_t feature_loops = 0;     // loops replaced by a feature fan
  std::size_t edge_points = 0;       // rank-2 feature points
  std::size_t corner_points = 0;     // rank-3 feature points
  std::size_t rejected_feature_points = 0;  // feature fans that would fold or degenerate (plain triangulation kept)
  std::size_t center_points = 0;     // extra vertices for long non-feature loops
  std::size_t synthesized_crossings = 0;  // sign-change edges without a crossing (axes disagreed)
  std::size_t flips = 0;             // edge flips done between fans
  std::size_t feature_edges = 0;     // edges marked e:feature
  std::size_t faces = 0, vertices = 0;
  bool closed = false;               // every edge has two faces
  bool manifold = false;             // no edge with > 2 faces, faces walk each edge in opposite directions, single vertex fans
  std::size_t memory_peak_bytes = 0; // estimate: band arrays + output arrays + the dexel
  double time_band_s = 0, time_cells_s = 0, time_flip_s = 0, time_mesh_s = 0, time_s = 0;
};

// The rows every grid extraction shares, for the tables of the isosurface and wrap stages
// (pipeline/core/params.h); `resolution` is the stage's own range and doc.
template <class P>
void extraction_rows(ParamTable<P>& p, ParamRange resolution, const std::string& resolution_doc) {
  static_assert(std::is_base_of_v<ExtractionParams, P>);
  p.integer("resolution", &P::resolution, resolution,
            "cells along the longest side of the padded bounding box; " + resolution_doc)
      .number("voxel_size", &P::voxel_size, kInputUnits, at_least(0), "cell size, instead of resolution; 0 = off")
      .integer("padding_cells", &P::padding_cells, in(1, 16), "empty cells around the bounding box")
      .number("feature_angle_deg", &P::feature_angle_deg, kDegrees, above_to(0, 180),
              "a cell whose surface normals span a cone wider than this gets a feature point (Extended Marching "
              "Cubes); 180 = plain Marching Cubes")
      .number("corner_angle_deg", &P::corner_angle_deg, kDegrees, above_to(0, 90), "a feature point is a corner beyond this")
      .number("singular_value_threshold", &P::singular_value_threshold, "", in(0, 0.99),
              "relative singular values dropped in the feature-point solve")
      .flag("flip_features", &P::flip_features, "flip edges so neighbouring feature points connect")
      .count("max_faces", &P::max_faces, in(1, 1e10), "cap on the output faces");
}

}  // namespace meshprep
