// A sampled scalar volume, the solid of a volume input (isosurface.h): the solid is {f > iso}
// (or {f < iso}) of the trilinear interpolant f of the samples (Kobbelt et al. 2001, "Feature
// sensitive surface extraction from volume data").
#pragma once

#include "pipeline/core/mesh.h"

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace meshprep {

// Samples on a regular lattice: sample (i, j, k) sits at origin + (i·spacing[0], j·spacing[1],
// k·spacing[2]) and is values[i + dims[0]·(j + dims[1]·k)] (x fastest). Readers (io/volume_io.h)
// store every voxel type as float (integers above 2^24 and doubles are rounded).
struct Volume {
  std::array<int, 3> dims{0, 0, 0};  // samples per axis, each >= 1
  Vec3 spacing{1, 1, 1};             // distance between samples per axis, > 0
  Vec3 origin{0, 0, 0};              // position of sample (0, 0, 0)
  std::vector<float> values;         // dims[0]·dims[1]·dims[2] finite samples, x fastest

  std::size_t voxel_count() const {
    return std::size_t(dims[0] > 0 ? dims[0] : 0) * std::size_t(dims[1] > 0 ? dims[1] : 0) *
           std::size_t(dims[2] > 0 ? dims[2] : 0);
  }
  std::size_t index(int i, int j, int k) const {
    return std::size_t(i) + std::size_t(dims[0]) * (std::size_t(j) + std::size_t(dims[1]) * std::size_t(k));
  }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
};

// Throws Error(InvalidInput, "volume", reason) unless the volume has at least 2 samples per axis,
// finite positive spacing, a finite origin and dims-product finite values.
void check_volume(const Volume& volume);

// The box spanned by the samples: [origin, origin + (dims - 1)·spacing].
std::pair<Vec3, Vec3> volume_bounds(const Volume& volume);

}  // namespace meshprep
