// A flat triangle soup: what readers produce and writers consume. Flat arrays, no per-element
// allocation; the halfedge mesh is built from it (mesh_build.h) once indices are trusted.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace meshprep {

struct TriangleSoup {
  std::vector<double> positions;         // x0 y0 z0 x1 y1 z1 ...
  std::vector<std::uint32_t> triangles;  // i0 j0 k0 i1 j1 k1 ... (indices into positions/3)
  std::vector<std::int32_t> face_region; // one per triangle (empty = all region 0)
  std::vector<std::string> region_names; // index = region id (may be empty)

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return triangles.size() / 3; }
  std::array<double, 3> vertex(std::size_t i) const {
    return {positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]};
  }
  int region(std::size_t t) const { return face_region.empty() ? 0 : face_region[t]; }
};

// Merge vertices with bit-identical coordinates (+0.0 and -0.0 are the same); remaps triangle
// indices, keeps first-occurrence order. Returns the number of vertices removed. O(n) hashing.
std::size_t weld_exact(TriangleSoup& soup);

}  // namespace meshprep
