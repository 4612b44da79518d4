// Topology and geometry checks of a closed output surface, shared by the isosurface and wrap
// tests: edge and vertex manifoldness, orientation, volume, Euler characteristic.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>

namespace meshprep::test {

struct SurfaceCheck {
  std::size_t faces = 0, vertices = 0, edges = 0;
  std::size_t boundary_edges = 0;        // edges with one face
  std::size_t nonmanifold_vertices = 0;  // vertices whose faces form more than one fan
  std::size_t degenerate_faces = 0;      // area below 1e-12 of the squared bbox diagonal
  std::size_t components = 0;            // face-connected components
  long euler = 0;                        // V - E + F
  double volume = 0;                     // signed (positive = outward orientation)
  double area = 0;
  bool closed_manifold() const { return faces > 0 && boundary_edges == 0 && nonmanifold_vertices == 0; }
};
SurfaceCheck check_surface(const Mesh& mesh);

}  // namespace meshprep::test
