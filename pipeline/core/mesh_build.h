// Conversion between the flat TriangleSoup and the halfedge Mesh. Building never drops a face
// silently: OpenMesh refuses faces on "complex" (non-manifold) edges or vertices, so the builder
// first cuts the soup into manifold fans (each vertex duplicated once per fan of faces around
// it), then adds faces; every duplicated vertex and every face that still needed its own
// vertices is counted.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshprep {

struct BuildStats {
  std::size_t faces_in = 0;
  std::size_t faces_added = 0;
  std::size_t invalid_faces_skipped = 0;       // repeated index in one face (i==j etc.)
  std::size_t nonmanifold_edges = 0;           // edges with more than two faces, or two faces walking it the same way
  std::size_t vertices_split = 0;              // extra vertex copies made to resolve non-manifold edges/vertices
  std::size_t faces_isolated = 0;              // faces OpenMesh still refused, added with their own vertices
};

// Halfedge pairing of a soup. Halfedge h = 3*t + k of triangle t runs from triangles[h] to
// triangles[3*t + (k+1)%3]. mate[h] is the other triangle's halfedge on the same undirected edge
// when exactly two triangles share that edge (walked in either direction), else kNoMate
// (boundary edge, edge with more than two triangles, or a triangle with a repeated index).
inline constexpr std::uint32_t kNoMate = 0xffffffffu;
struct EdgeMates {
  std::vector<std::uint32_t> mate;           // 3 * triangle_count entries
  std::vector<std::uint8_t> valid;           // per triangle: 1 unless it has a repeated index
  std::size_t edges = 0;                     // undirected edges of valid triangles
  std::size_t boundary_edges = 0;            // edges with one triangle
  std::size_t crowded_edges = 0;             // edges with more than two triangles
  std::size_t same_direction_edges = 0;      // edges with two triangles walking it the same way
  std::size_t invalid_faces = 0;             // triangles with a repeated index
};
// O(n) bucketing by the smaller endpoint; throws Error(InvalidInput) on an index out of range.
EdgeMates pair_edges(const TriangleSoup& soup);

// Build a halfedge mesh from a soup (indices must be in range: readers guarantee it).
Mesh build_mesh(const TriangleSoup& soup, BuildStats* stats = nullptr);

// Flatten a mesh (non-deleted elements, compact indices) into a soup, keeping regions.
TriangleSoup to_soup(const Mesh& mesh);

}  // namespace meshprep
