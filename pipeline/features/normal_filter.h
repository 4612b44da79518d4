// Bilateral filtering of the face normal field (Zheng, Fu, Au, Tai: Bilateral normal filtering
// for mesh denoising, IEEE TVCG 2011): each face normal becomes the normalized sum of its
// vertex-neighbour faces' normals weighted by area, a spatial Gaussian of the centroid distance
// and a range Gaussian of the normal difference, so noise is smoothed while sharp creases (large
// normal differences) are kept. Only normals are filtered; positions are not touched.
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"

#include <vector>

namespace meshprep {

struct BilateralNormalParams {
  int iterations = 10;             // filter passes (default 10, range [1, 200])
  double sigma_normal = 0.4;       // range sigma in |n_i - n_j| units (default 0.4, range [0.01, 2])
  double sigma_spatial_rel = 0.5;  // spatial sigma / mean edge-adjacent centroid distance (default 0.5, range (0, 10])
};

struct BilateralNormalResult {
  double mean_change_deg = 0;      // mean angle between input and output normals (non-degenerate faces)
  double sigma_spatial = 0;        // spatial sigma used (input units)
};

// Filters `normals` (unit, by face index; zero for degenerate faces, which stay zero) in place.
// `areas` by face index. Checks ctx for cancellation between passes.
BilateralNormalResult bilateral_filter_normals(const Mesh& mesh, const std::vector<double>& areas,
                                               std::vector<Vec3>& normals,
                                               const BilateralNormalParams& params, const Context& ctx);

}  // namespace meshprep
