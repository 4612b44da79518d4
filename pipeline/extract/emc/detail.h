// Internals of the Extended Marching Cubes extractor (isosurface.h), shared by emc_*.cpp.
// Cube conventions: corner c = dx + 2 dy + 4 dz; edge e = 4 a + db + 2 dc runs along axis a from
// the corner with offset db along b = (a+1)%3 and dc along c = (a+2)%3; face f = 2 a + side is
// the face normal to axis a at coordinate `side`. Cell-local coordinates are in grid units from
// the cell's minimum corner.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/extract/dexel.h"

#include <array>
#include <cstdint>

namespace meshprep::emc {

struct CubeTables {
  std::array<std::array<int, 3>, 8> corner_offset;  // corner -> (dx, dy, dz)
  std::array<std::array<int, 2>, 12> edge_corner;    // edge -> (start corner, end corner)
  std::array<std::array<int, 2>, 12> edge_face;      // edge -> the two faces containing it
  std::array<std::array<int, 4>, 6> face_corner;     // face -> corners counter-clockwise seen from outside the cell
  std::array<std::array<int, 4>, 6> face_edge;       // face -> edge from face_corner[k] to face_corner[k+1]
};
const CubeTables& cube();

// Settings derived from IsosurfaceParams once per run.
struct Settings {
  double cos_feature = 0;     // feature loop when min dot of two normals < this
  double sin_corner = 0;      // corner when max |n . edge direction| > this
  double sv_threshold = 0.1;
  double clamp_margin = 0;
  double clearance = 0.01;
  bool features = true;
};

struct EdgePoint {
  Vec3 p{0, 0, 0};   // cell-local position
  Vec3 n{0, 0, 0};   // unit outward normal (the dexel's, or the axis direction when synthesized)
  bool synthesized = false;
  std::int32_t tag = -1;
};

enum class LoopKind : std::uint8_t { Fan = 0, Center = 1, Feature = 2 };

// The patch of one cell: closed loops of edge points, each triangulated as a fan.
struct CellPatch {
  std::uint8_t signs = 0;        // bit c set = corner c inside
  std::uint16_t edge_mask = 0;   // sign-change edges
  int synthesized = 0;           // edge points without a dexel crossing
  int rejected_features = 0;     // feature loops whose fan would fold or degenerate
  std::array<EdgePoint, 12> pt;  // indexed by edge
  int loops = 0;
  std::array<std::uint8_t, 5> loop_begin{};  // loop l = loop_edge[loop_begin[l] .. loop_begin[l+1])
  std::array<std::uint8_t, 12> loop_edge{};  // edges in loop order (outward orientation)
  std::array<LoopKind, 4> kind{};
  std::array<std::uint8_t, 4> apex{};        // Fan: position in the loop of the fan apex
  std::array<std::uint8_t, 4> rank{};        // Feature: 2 edge, 3 corner
  std::array<Vec3, 4> extra{};               // Center / Feature: the added vertex (cell-local)

  int loop_size(int l) const { return loop_begin[l + 1] - loop_begin[l]; }
  int extra_vertices() const {
    int n = 0;
    for (int l = 0; l < loops; ++l) n += kind[l] != LoopKind::Fan;
    return n;
  }
  int triangles() const {
    int n = 0;
    for (int l = 0; l < loops; ++l) n += kind[l] == LoopKind::Fan ? loop_size(l) - 2 : loop_size(l);
    return n;
  }
};

// Inside test of grid vertex (i, j, k): majority of the three dexel lines through it; vertices
// on the grid boundary are outside.
// With `one_axis` the x line alone decides (for consistent dexels).
bool vertex_inside(const TriDexel& d, int i, int j, int k, bool one_axis = false);
std::uint8_t cell_signs(const TriDexel& d, int i, int j, int k, bool one_axis = false);

// Fills `patch` for cell (i, j, k) with corner signs `signs` (edge points, loops, feature points).
void evaluate_cell(const TriDexel& d, const Settings& s, int i, int j, int k, std::uint8_t signs, CellPatch& patch);

// Feature analysis of loop l (emc_feature.cpp): sets kind/rank/extra when the loop's normals span
// a cone wider than the feature angle; returns false (kind untouched) otherwise.
bool feature_point(const Settings& s, CellPatch& patch, int l);

}  // namespace meshprep::emc
