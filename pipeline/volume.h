// A sampled scalar volume and its tri-dexel Hermite data (Kobbelt et al. 2001, "Feature sensitive
// surface extraction from volume data"): the solid is {f > iso} (or {f < iso}) of the trilinear
// interpolant f of the samples. Restricted to an axis-parallel grid line the trilinear
// interpolant is linear inside every volume cell (the two other coordinates are fixed), so every
// crossing is the exact root of a linear piece, wherever the grid lies relative to the lattice.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/dexel.h"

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

// Default grid sizing for a volume when the job gives none: voxel_size = the smallest spacing
// (for isotropic spacing the grid vertices then coincide with the samples and the grid has the
// volume's own cell count plus the padding), padding 2 cells; other fields at their defaults.
// Use with make_grid(volume_bounds(v).first, volume_bounds(v).second, params).
GridParams volume_grid_params(const Volume& volume);

// Tri-dexel data of the solid {f > iso} (inside_above) or {f < iso} (otherwise) on `grid`, where
// f is the trilinear interpolant of the samples inside volume_bounds and the solid ends at the
// box (points outside it are outside, so the solid is clipped by the box; a crossing on the box
// has the box face normal). A value equal to iso is outside. Grid-vertex classification is the
// same on all three lines through a vertex (one canonical trilinear evaluation per vertex), so
// TriDexel::vertex_inside agrees for every axis.
// Normals: the outward normal is -grad f (inside_above) or +grad f, where grad f is the
// trilinear interpolation of central-difference gradients at the samples (one-sided on the box
// faces): continuous across cells, so smoother than the piecewise-constant gradient of the
// interpolant, and exact for a linear field. Where it vanishes, the exact gradient of the
// trilinear interpolant is used, and where that vanishes too, the line direction.
// Tags are -1. Throws what check_volume throws, Error(ResourceLimit) past the crossing cap.
TriDexel volume_dexels(const Volume& volume, double iso, const Grid& grid, bool inside_above = true);

}  // namespace meshprep
