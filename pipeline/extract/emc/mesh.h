// Fast halfedge construction of a closed, edge-manifold triangle soup (the extractor's output),
// linking OpenMesh's arrays directly instead of add_face's per-face searches.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace meshprep::emc {

// Builds `out` from a soup given as flat arrays (`positions`: 3 doubles per vertex, `triangles`:
// 3 indices per face, `face_region`: one per face or empty = all region 0; vertex i = soup vertex
// i, face t = soup triangle t) when every undirected edge has exactly two triangles walking it
// in opposite directions; returns false (out left empty) otherwise. `nonmanifold_vertices`
// counts vertices whose faces form more than one fan.
bool build_closed_mesh(std::span<const double> positions, std::span<const std::uint32_t> triangles,
                       std::span<const std::int32_t> face_region, const std::vector<std::string>& region_names, Mesh& out,
                       std::size_t& nonmanifold_vertices);

}  // namespace meshprep::emc
