// Conversion between the flat TriangleSoup and the halfedge Mesh. Building never drops a face
// silently: OpenMesh refuses faces on "complex" (non-manifold) edges or vertices, so the builder
// first cuts the soup into manifold fans (each vertex duplicated once per fan of faces around
// it), then adds faces; every duplicated vertex and every face that still needed its own
// vertices is counted.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <cstddef>

namespace meshprep {

struct BuildStats {
  std::size_t faces_in = 0;
  std::size_t faces_added = 0;
  std::size_t invalid_faces_skipped = 0;       // repeated index in one face (i==j etc.)
  std::size_t nonmanifold_edges = 0;           // edges with more than two faces, or two faces walking it the same way
  std::size_t vertices_split = 0;              // extra vertex copies made to resolve non-manifold edges/vertices
  std::size_t faces_isolated = 0;              // faces OpenMesh still refused, added with their own vertices
};

// Build a halfedge mesh from a soup (indices must be in range: readers guarantee it).
Mesh build_mesh(const TriangleSoup& soup, BuildStats* stats = nullptr);

// Flatten a mesh (non-deleted elements, compact indices) into a soup, keeping regions.
TriangleSoup to_soup(const Mesh& mesh);

}  // namespace meshprep
