// Edge flips between neighbouring feature fans (Extended Marching Cubes, emc_flip.cpp).
#pragma once

#include "pipeline/core/mesh.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace meshprep::emc {

// A fan face (apex, a, b) of a feature loop; its base edge (a, b) is shared with the cell across
// the face. Stored with a < b for sorting.
struct FanBase {
  std::uint32_t a = 0, b = 0;  // base edge vertices, a < b
  std::uint32_t tri = 0;       // face index; triangles[3 tri] is the feature point
};

// Flips every base edge shared by two feature fans (see emc_flip.cpp for the conditions);
// appends the new feature-point edges to feature_edges. Returns the number of flips.
std::size_t flip_fan_edges(std::span<const double> positions, std::span<std::uint32_t> triangles,
                           std::vector<FanBase>& bases, std::vector<std::array<std::uint32_t, 2>>& feature_edges);

}  // namespace meshprep::emc
