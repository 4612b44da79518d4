// Fast halfedge construction of a closed, edge-manifold triangle soup (the extractor's output),
// linking OpenMesh's arrays directly instead of add_face's per-face searches.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <cstddef>

namespace meshprep::emc {

// Builds `out` (vertex i = soup vertex i, face t = soup triangle t, regions kept) when every
// undirected edge of the soup has exactly two triangles walking it in opposite directions;
// returns false (out untouched) otherwise. `nonmanifold_vertices` counts vertices whose faces
// form more than one fan.
bool build_closed_mesh(const TriangleSoup& soup, Mesh& out, std::size_t& nonmanifold_vertices);

}  // namespace meshprep::emc
