// Tri-dexels of a sampled volume (volume.h), the `isosurface` stage's producer for volume inputs.
// Restricted to an axis-parallel grid line the trilinear interpolant is linear inside every volume
// cell (the two other coordinates are fixed), so every crossing is the exact root of a linear
// piece, wherever the grid lies relative to the lattice.
#pragma once

#include "pipeline/extract/dexel.h"
#include "pipeline/volume.h"

namespace meshprep {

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
// `progress`: as TriDexel::build_axis's.
TriDexel volume_dexels(const Volume& volume, double iso, const Grid& grid, bool inside_above = true,
                       const TriDexel::Progress& progress = {});

}  // namespace meshprep
