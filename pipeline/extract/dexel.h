// Tri-dexel Hermite data of a solid on a regular cubic grid (Kobbelt et al. 2001, "directed
// distances"): every grid line parallel to an axis carries the exact, sorted crossings of the
// solid's surface along it, each with the unit outward normal there. Inside/outside of any grid
// vertex and the intersection point and normal of any grid edge follow from it, so it is the
// one input of the Extended Marching Cubes extractor (emc.h), whoever produced it: CSG
// (exact ray/primitive intervals), a sampled volume (the trilinear interpolant is linear along
// grid lines), or a triangle mesh (projection of each triangle onto the lines it covers).
// Memory is proportional to the surface (crossings) plus one offset per grid line, never to the
// number of cells: 1024³ costs 3 · 1025² offsets.
#pragma once

#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/mesh.h"
#include "pipeline/extraction.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace meshprep {

// Sizing of a grid around a bounding box.
struct GridParams {
  // Cells along the longest side of the padded bounding box. Default 64, range [4, max_resolution].
  int resolution = 64;
  // Cell size in input units; when > 0 it replaces `resolution`. Default 0, range >= 0.
  double voxel_size = 0;
  // Empty cells added around the bounding box on every side, so every grid line starts and ends
  // outside the solid. Default 2, range [1, 16].
  int padding_cells = 2;
  // Largest number of cells along any axis (the job's cap; past it: Error(ResourceLimit)).
  // Default 2048, range [4, 8192].
  int max_resolution = 2048;
};

// The grid for the box [lo, hi]: cubic cells, the box centred, padding_cells empty cells on every
// side. Throws Error(InvalidJob) on bad params or an empty/non-finite box, Error(ResourceLimit)
// when an axis would need more than max_resolution cells.
Grid make_grid(const Vec3& lo, const Vec3& hi, const GridParams& params);

// The grid sizing of a stage's extraction parameters.
inline GridParams grid_params(const ExtractionParams& p) {
  GridParams g;
  g.resolution = p.resolution;
  g.voxel_size = p.voxel_size;
  g.padding_cells = p.padding_cells;
  g.max_resolution = p.max_resolution;
  return g;
}

// One surface crossing on a grid line.
struct Crossing {
  double s = 0;          // position along the line in grid units: world = origin[axis] + s * h
  Vec3 normal{0, 0, 0};  // unit outward normal of the surface at the crossing
  std::int32_t tag = -1; // producer's label (CSG primitive, mesh region); -1 = none
};

// The crossings of all grid lines along the three axes. For axis a the other two axes are
// b = (a+1)%3 and c = (a+2)%3; the line through vertices (.., ib, ic) has index ib + n[b] * ic.
// Along every line the crossings are sorted by s and alternate entering / leaving, starting
// with an entering one (lines start outside: the grid is padded). Producers must guarantee this.
class TriDexel {
 public:
  TriDexel() = default;
  explicit TriDexel(const Grid& grid);

  const Grid& grid() const { return grid_; }
  static int axis_b(int a) { return (a + 1) % 3; }
  static int axis_c(int a) { return (a + 2) % 3; }
  std::size_t line_count(int a) const { return std::size_t(grid_.n[axis_b(a)]) * std::size_t(grid_.n[axis_c(a)]); }
  std::size_t line_index(int a, int ib, int ic) const { return std::size_t(ib) + std::size_t(grid_.n[axis_b(a)]) * std::size_t(ic); }

  std::span<const Crossing> line(int a, std::size_t index) const {
    const auto& off = offsets_[a];
    return {crossings_[a].get() + off[index], crossings_[a].get() + off[index + 1]};
  }
  std::span<const Crossing> line(int a, int ib, int ic) const { return line(a, line_index(a, ib, ic)); }

  // Inside test of the point at grid coordinate s on a line: an odd number of crossings before it.
  bool inside(int a, std::size_t index, double s) const;
  // Inside test of grid vertex (i, j, k) read off the line along axis a through it.
  bool vertex_inside(int a, int i, int j, int k) const;
  // World position of the point at s on line (a, ib, ic).
  Vec3 point(int a, int ib, int ic, double s) const;

  // Fills all lines of axis a: fill(ib, ic, out) appends that line's crossings to `out` (sorted,
  // alternating, see above). Lines run in parallel over ic slabs; `fill` must be thread-safe.
  // Throws Error(ResourceLimit) when the axis would hold more than max_crossings crossings.
  // `progress` (when set) gets the share of all three axes done, (a + slabs done / slabs) / 3,
  // on the calling thread, as the slabs finish.
  using FillFn = std::function<void(int ib, int ic, std::vector<Crossing>& out)>;
  using Progress = std::function<void(double fraction)>;
  void build_axis(int a, const FillFn& fill, const Progress& progress = {}, std::size_t max_crossings = std::size_t(1) << 31);

  std::size_t crossing_count(int a) const { return count_[a]; }
  std::size_t crossing_count() const { return crossing_count(0) + crossing_count(1) + crossing_count(2); }
  std::size_t memory_bytes() const;

 private:
  Grid grid_;
  std::array<std::vector<std::uint64_t>, 3> offsets_;
  std::array<Buffer<Crossing>, 3> crossings_;  // huge pages, count_[a] each
  std::array<std::size_t, 3> count_{0, 0, 0};
};

}  // namespace meshprep
