// What the two grid-extraction stages share: `isosurface` (isosurface.h: CSG and volume inputs)
// and `wrap` (wrap.h: meshes) both size a padded cubic grid around the solid and run Extended
// Marching Cubes (Kobbelt et al. 2001) on its tri-dexel Hermite data with these parameters, and
// both report the grid and what the extractor achieved.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"
#include "pipeline/core/results.h"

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

  // The report's fields (pipeline/core/results.h), one per member.
  template <class V>
  void fields(V&& v) const {
    v("origin", std::array<double, 3>{origin[0], origin[1], origin[2]}, "input units", "position of grid vertex (0, 0, 0)");
    v("cell_size", h, "input units", "edge length of the cubic cells");
    v("cells", std::array<int, 3>{n[0] - 1, n[1] - 1, n[2] - 1}, "", "cells per axis");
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
  std::size_t band_cells = 0;
  std::size_t closure_cells = 0;
  std::size_t surface_cells = 0;
  std::size_t loops = 0;
  std::size_t feature_loops = 0;
  std::size_t edge_points = 0;
  std::size_t corner_points = 0;
  std::size_t rejected_feature_points = 0;
  std::size_t center_points = 0;
  std::size_t synthesized_crossings = 0;
  std::size_t flips = 0;
  std::size_t feature_edges = 0;
  std::size_t faces = 0, vertices = 0;
  bool closed = false;
  bool manifold = false;
  std::size_t memory_peak_bytes = 0;
  double time_band_s = 0, time_cells_s = 0, time_flip_s = 0, time_mesh_s = 0, time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("band_cells", band_cells, "", "cells visited (touched by a crossing, plus band closure)");
    v("closure_cells", closure_cells, "", "of those, added because a neighbour's face had a sign change");
    v("surface_cells", surface_cells, "", "cells with a sign change (a patch)");
    v("loops", loops, "", "patch components");
    v("feature_loops", feature_loops, "", "loops replaced by a feature fan");
    v("edge_points", edge_points, "", "rank-2 feature points");
    v("corner_points", corner_points, "", "rank-3 feature points");
    v("rejected_feature_points", rejected_feature_points, "", "feature fans that would fold or degenerate (plain triangulation kept)");
    v("center_points", center_points, "", "extra vertices for long non-feature loops");
    v("synthesized_crossings", synthesized_crossings, "", "sign-change edges without a crossing (axes disagreed)");
    v("flips", flips, "", "edge flips done between fans");
    v("feature_edges", feature_edges, "", "edges marked e:feature");
    v("faces", faces, "", "faces of the output");
    v("vertices", vertices, "", "vertices of the output");
    v("closed", closed, "", "every edge has two faces");
    v("manifold", manifold, "", "no edge with > 2 faces, faces walk each edge in opposite directions, single vertex fans");
    v("memory_peak_bytes", memory_peak_bytes, "bytes", "estimate: band arrays + output arrays + the dexel");
    v("time_band_s", time_band_s, "s", "band cells");
    v("time_cells_s", time_cells_s, "s", "cell patches and feature points");
    v("time_flip_s", time_flip_s, "s", "feature edge flips");
    v("time_mesh_s", time_mesh_s, "s", "mesh building");
    v("time_s", time_s, "s", "whole extraction");
  }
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
