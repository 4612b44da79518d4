// The job's `isosurface` stage: a solid input (CSG: exact tri-dexels, csg.h; sampled volume:
// volume.h) on a padded cubic grid, extracted by Extended Marching Cubes (isosurface.h). These
// are its parameters as the job gives them: the grid sizing and the extraction's own.
#pragma once

#include "pipeline/dexel.h"
#include "pipeline/isosurface.h"

#include <cstddef>

namespace meshprep {

struct IsosurfaceStageParams {
  // Cells along the longest side of the padded bounding box; 0 = automatic: 64 for a CSG input,
  // the volume's own sample spacing for a volume. Default 0, range 0 or [4, 2048] (2048 is the
  // job's cap: beyond it the job is refused).
  int resolution = 0;
  // Cell size in input units; when > 0 it replaces `resolution` (the grid must still stay within
  // 2048 cells per axis, else Error(ResourceLimit)). Default 0, range >= 0.
  double voxel_size = 0;
  // Empty cells around the bounding box on every side. Default 2, range [1, 16].
  int padding_cells = 2;
  // Extraction (see IsosurfaceParams): feature cone angle (180 = plain Marching Cubes), corner
  // angle, dropped singular values, feature flips, output cap.
  double feature_angle_deg = 30;
  double corner_angle_deg = 30;
  double singular_value_threshold = 0.1;
  bool flip_features = true;
  std::size_t max_faces = 50'000'000;

  GridParams grid() const {
    GridParams g;
    g.resolution = resolution > 0 ? resolution : 64;
    g.voxel_size = voxel_size;
    g.padding_cells = padding_cells;
    g.max_resolution = 2048;
    return g;
  }
  IsosurfaceParams extraction() const {
    IsosurfaceParams p;
    p.feature_angle_deg = feature_angle_deg;
    p.corner_angle_deg = corner_angle_deg;
    p.singular_value_threshold = singular_value_threshold;
    p.flip_features = flip_features;
    p.max_faces = max_faces;
    return p;
  }
};

}  // namespace meshprep
