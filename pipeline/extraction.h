// Parameters shared by every extraction of a surface on a grid: the `isosurface` stage (CSG and
// volume inputs) and the `wrap` stage (meshes) size a padded cubic grid (dexel.h) and run
// Extended Marching Cubes on it (isosurface.h) with these.
#pragma once

#include "pipeline/core/params.h"
#include "pipeline/dexel.h"
#include "pipeline/isosurface.h"

#include <cstddef>

namespace meshprep {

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
  // Extended Marching Cubes (see IsosurfaceParams for the meaning): a cell whose normals span a
  // cone wider than feature_angle_deg gets a feature point (180 = plain Marching Cubes), a corner
  // beyond corner_angle_deg; relative singular values below singular_value_threshold are dropped;
  // flips connect neighbouring feature points; max_faces caps the output.
  double feature_angle_deg = 30;
  double corner_angle_deg = 30;
  double singular_value_threshold = 0.1;
  bool flip_features = true;
  std::size_t max_faces = 50'000'000;

  GridParams grid() const {
    GridParams g;
    g.resolution = resolution;
    g.voxel_size = voxel_size;
    g.padding_cells = padding_cells;
    g.max_resolution = max_resolution;
    return g;
  }
  IsosurfaceParams isosurface() const {
    IsosurfaceParams p;
    p.feature_angle_deg = feature_angle_deg;
    p.corner_angle_deg = corner_angle_deg;
    p.singular_value_threshold = singular_value_threshold;
    p.flip_features = flip_features;
    p.max_faces = max_faces;
    return p;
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
