// Tri-dexels of a triangle mesh (the `wrap` stage's producer; wrap.h): every triangle projected
// onto the grid lines it covers, then one inside vote of the three axes per grid vertex.
#pragma once

#include "pipeline/core/soup.h"
#include "pipeline/extract/dexel.h"
#include "pipeline/wrap.h"

namespace meshprep {

// Tri-dexels of a triangle soup on `grid`: each triangle is projected along every axis onto the
// grid lines it covers (exact edge tie rule: a line through a shared edge or vertex is counted by
// exactly one triangle of a consistent fan), s from the barycentric coordinates, the unit face
// normal. Inside rule per line: nonzero signed crossing count (the winding number along the
// line; overlapping parts are unions, inverted parts count), then the majority of the three
// lines through every grid vertex (holes and stray faces disturb only one axis locally), grid
// boundary outside. Every line is rebuilt to one crossing per voted sign-change edge: the hit
// that makes that transition on its own line (entering: the first, leaving: the last, so
// overlapping parts unite), else a hit oriented that way, else any hit in the edge (normal
// flipped), else the edge midpoint with the axis normal. Crossing tags are face regions.
// Throws Error(InvalidInput) on indices out of range, Error(ResourceLimit) past the dexel cap.
// `progress` (when set) gets the share done, in [0, 1], on the calling thread.
TriDexel mesh_dexels(const TriangleSoup& soup, const Grid& grid, MeshDexelStats* stats = nullptr,
                     const TriDexel::Progress& progress = {});

}  // namespace meshprep
