// Test shapes for the remesh stage: an aliased box (plain marching tetrahedra of a box's signed
// distance on a grid offset from the box, so every sharp edge is cut into a chamfer band).
#pragma once

#include "pipeline/core/soup.h"

namespace meshprep::test {

// Marching tetrahedra (6 tetrahedra per cube around its main diagonal, vertices shared along grid
// edges) of the signed distance of the box [lo, hi]^3 on an n^3-cell grid over
// [lo - pad, hi + pad]^3 with pad = 1.5 cells + `offset` cells (offset in (0, 1) keeps the box
// edges between grid nodes). Closed, outward oriented, every vertex exactly on the box surface.
TriangleSoup aliased_box(double lo = 0, double hi = 1, int n = 24, double offset = 0.37);

}  // namespace meshprep::test
