// Ear clipping of one closed polygon in space (Meisters 1975, the two-ears theorem; the min-angle
// greedy choice of Liepa 2003, "Filling holes in meshes"): the ear whose smallest angle is
// largest is cut first, preferring ears that are convex and empty seen along the polygon's
// Newell normal. Shared by hole filling (clean) and the vertex blends of profile replacement.
#pragma once

#include "pipeline/core/mesh.h"

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

namespace meshprep {

// Triangulates polygon p (at least 3 points, in order) into out as index triples (a, i, c): the
// ear at i between its neighbours a and c, in p's orientation. `cuttable(a, c)` may forbid a
// diagonal (an edge the mesh already has); strict: only convex, empty ears with no angle under
// 0.5° (else the best reflex one is taken when no such ear is left). False when no allowed ear is left.
bool ear_clip(const std::vector<Vec3>& p, std::vector<std::array<std::size_t, 3>>& out, bool strict,
              const std::function<bool(std::size_t, std::size_t)>& cuttable = {});

}  // namespace meshprep
